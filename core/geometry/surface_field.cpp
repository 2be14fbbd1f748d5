#include "core/geometry/surface_field.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "core/common/error.h"
#include "core/geometry/kd_tree.h"

namespace geomatch {
namespace {

// An undirected edge as a map key.
uint64_t EdgeKey(int a, int b) {
  return (static_cast<uint64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
}

// One round: split every triangle with an edge longer than max_edge into four.
TriMesh SplitLong(const TriMesh& mesh, double max_edge) {
  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(mesh.NumVertices() * 2);
  for (int v = 0; v < mesh.NumVertices(); ++v) vertices.push_back(mesh.vertices.row(v).transpose());
  std::unordered_map<uint64_t, int> midpoint;  // edge (low index, high index) -> new vertex
  auto mid = [&](int a, int b) {
    const auto [it, added] = midpoint.try_emplace(EdgeKey(a, b), static_cast<int>(vertices.size()));
    if (added) vertices.push_back(0.5 * (vertices[a] + vertices[b]));
    return it->second;
  };
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3i t = mesh.faces.row(f).transpose();
    double longest = 0;
    for (int e = 0; e < 3; ++e) longest = std::max(longest, (vertices[t[e]] - vertices[t[(e + 1) % 3]]).norm());
    if (longest <= max_edge) {
      faces.push_back(t);
      continue;
    }
    const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
    faces.push_back({t[0], ab, ca});
    faces.push_back({ab, t[1], bc});
    faces.push_back({ca, bc, t[2]});
    faces.push_back({ab, bc, ca});
  }
  // A neighbour that was not split keeps its long edge whole: the new midpoint on it would be a
  // T-junction. Such triangles are split in two at each midpoint their edges got, until none is left.
  auto midpoint_on = [&](const Eigen::Vector3i& t, int* edge) {
    for (int e = 0; e < 3; ++e) {
      const auto it = midpoint.find(EdgeKey(t[e], t[(e + 1) % 3]));
      if (it != midpoint.end()) {
        *edge = e;
        return it->second;
      }
    }
    return -1;
  };
  std::vector<Eigen::Vector3i> closed;
  closed.reserve(faces.size());
  while (!faces.empty()) {
    const Eigen::Vector3i t = faces.back();
    faces.pop_back();
    int e = 0;
    const int m = midpoint_on(t, &e);
    if (m < 0) {
      closed.push_back(t);
      continue;
    }
    const int a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
    faces.push_back({a, m, c});  // both keep the winding
    faces.push_back({m, b, c});
  }
  TriMesh out;
  out.vertices.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  for (size_t v = 0; v < vertices.size(); ++v) out.vertices.row(static_cast<Eigen::Index>(v)) = vertices[v].transpose();
  out.faces.resize(static_cast<Eigen::Index>(closed.size()), 3);
  for (size_t f = 0; f < closed.size(); ++f) out.faces.row(static_cast<Eigen::Index>(f)) = closed[f].transpose();
  return out;
}

}  // namespace

TriMesh Subdivided(const TriMesh& mesh, double max_edge, int max_vertices) {
  if (!(max_edge > 0)) throw Error("subdivision needs a positive edge length");
  TriMesh current = mesh;
  for (int round = 0; round < 12; ++round) {
    TriMesh next = SplitLong(current, max_edge);
    if (next.NumFaces() == current.NumFaces() || next.NumVertices() > max_vertices) break;
    current = std::move(next);
  }
  return current;
}

std::vector<float> InterpolateField(const Points& points, const std::vector<float>& values,
                                    const Points& at, int k) {
  if (points.rows() == 0) throw Error("a field needs at least one point");
  if (static_cast<Eigen::Index>(values.size()) != points.rows()) {
    throw Error("a field has " + std::to_string(values.size()) + " values for " + std::to_string(points.rows()) + " points");
  }
  for (float v : values) {
    if (!std::isfinite(v)) throw Error("a field's values must be finite");
  }
  const KdTree tree(points);
  std::vector<float> out(static_cast<size_t>(at.rows()));
  std::vector<double> d2;
  for (Eigen::Index i = 0; i < at.rows(); ++i) {
    const std::vector<int> near = tree.Nearest(at.row(i).transpose(), k, &d2);
    double sum = 0, weight = 0;
    for (size_t j = 0; j < near.size(); ++j) {
      if (d2[j] < 1e-24) {  // on a sample
        sum = values[near[j]], weight = 1;
        break;
      }
      sum += values[near[j]] / d2[j];
      weight += 1 / d2[j];
    }
    out[static_cast<size_t>(i)] = static_cast<float>(sum / weight);
  }
  return out;
}

}  // namespace geomatch
