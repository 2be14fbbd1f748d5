#include "core/geometry/primitives.h"

#include <cmath>
#include <vector>

namespace geomatch {
namespace {

TriMesh FromLists(const std::vector<Eigen::Vector3d>& vertices,
                  const std::vector<Eigen::Vector3i>& faces) {
  TriMesh mesh;
  mesh.vertices.resize(static_cast<int>(vertices.size()), 3);
  mesh.faces.resize(static_cast<int>(faces.size()), 3);
  for (size_t i = 0; i < vertices.size(); ++i) mesh.vertices.row(i) = vertices[i].transpose();
  for (size_t i = 0; i < faces.size(); ++i) mesh.faces.row(i) = faces[i].transpose();
  return mesh;
}

}  // namespace

TriMesh MakeBox(const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = size / 2;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  }
  // Two outward triangles per side.
  const std::vector<Eigen::Vector3i> f = {
      {0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},  // -z, +z
      {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},  // -y, +y
      {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // -x, +x
  return FromLists(v, f);
}

TriMesh MakeCylinder(double radius, double length, int segments) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  const double h = length / 2;
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
    v.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  const int bottom = static_cast<int>(v.size());
  v.emplace_back(0, 0, -h);
  const int top = static_cast<int>(v.size());
  v.emplace_back(0, 0, h);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const int b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * j, t1 = 2 * j + 1;
    f.emplace_back(b0, b1, t1);
    f.emplace_back(b0, t1, t0);
    f.emplace_back(bottom, b1, b0);
    f.emplace_back(top, t0, t1);
  }
  return FromLists(v, f);
}

TriMesh MakeSphere(double radius, int rings, int segments) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  v.emplace_back(0, 0, -radius);
  for (int r = 1; r < rings; ++r) {
    const double polar = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      v.emplace_back(radius * std::sin(polar) * std::cos(a), radius * std::sin(polar) * std::sin(a),
                     -radius * std::cos(polar));
    }
  }
  const int north = static_cast<int>(v.size());
  v.emplace_back(0, 0, radius);
  auto ring = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    f.emplace_back(0, ring(1, s + 1), ring(1, s));
    f.emplace_back(north, ring(rings - 1, s), ring(rings - 1, s + 1));
    for (int r = 1; r < rings - 1; ++r) {
      f.emplace_back(ring(r, s), ring(r, s + 1), ring(r + 1, s + 1));
      f.emplace_back(ring(r, s), ring(r + 1, s + 1), ring(r + 1, s));
    }
  }
  return FromLists(v, f);
}

TriMesh MakeTorus(double major, double minor, int ring_segments, int tube_segments) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < ring_segments; ++i) {
    const double u = 2 * M_PI * i / ring_segments;
    for (int j = 0; j < tube_segments; ++j) {
      const double w = 2 * M_PI * j / tube_segments;
      const double rho = major + minor * std::cos(w);
      v.emplace_back(rho * std::cos(u), rho * std::sin(u), minor * std::sin(w));
    }
  }
  auto id = [&](int i, int j) {
    return (i % ring_segments) * tube_segments + (j % tube_segments);
  };
  for (int i = 0; i < ring_segments; ++i) {
    for (int j = 0; j < tube_segments; ++j) {
      f.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      f.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return FromLists(v, f);
}

}  // namespace geomatch
