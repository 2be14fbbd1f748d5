#include "core/geometry/tri_mesh.h"

namespace geomatch {

TriMesh Transformed(const TriMesh& mesh, const Eigen::Isometry3d& T) {
  TriMesh out = mesh;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    out.vertices.row(i) = (T * mesh.vertices.row(i).transpose()).transpose();
  }
  return out;
}

TriMesh Scaled(const TriMesh& mesh, const Eigen::Vector3d& scale) {
  TriMesh out = mesh;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    out.vertices.row(i) = mesh.vertices.row(i).cwiseProduct(scale.transpose());
  }
  if (scale.prod() < 0) out.faces.col(1).swap(out.faces.col(2));
  return out;
}

void Append(TriMesh& mesh, const TriMesh& other) {
  const int v0 = mesh.NumVertices();
  const int f0 = mesh.NumFaces();
  mesh.vertices.conservativeResize(v0 + other.NumVertices(), 3);
  mesh.faces.conservativeResize(f0 + other.NumFaces(), 3);
  mesh.vertices.bottomRows(other.NumVertices()) = other.vertices;
  mesh.faces.bottomRows(other.NumFaces()) = other.faces.array() + v0;
}

Eigen::AlignedBox3d Bounds(const TriMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (int i = 0; i < mesh.NumVertices(); ++i) box.extend(mesh.vertices.row(i).transpose());
  return box;
}

namespace {
Eigen::Vector3d Corner(const TriMesh& mesh, int f, int c) {
  return mesh.vertices.row(mesh.faces(f, c)).transpose();
}
}  // namespace

double SurfaceArea(const TriMesh& mesh) {
  double area = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    area += 0.5 * (Corner(mesh, f, 1) - Corner(mesh, f, 0))
                      .cross(Corner(mesh, f, 2) - Corner(mesh, f, 0))
                      .norm();
  }
  return area;
}

double SignedVolume(const TriMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    volume += Corner(mesh, f, 0).dot(Corner(mesh, f, 1).cross(Corner(mesh, f, 2))) / 6.0;
  }
  return volume;
}

Eigen::Vector3d VolumeCentroid(const TriMesh& mesh) {
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = Corner(mesh, f, 0), b = Corner(mesh, f, 1), c = Corner(mesh, f, 2);
    const double v = a.dot(b.cross(c)) / 6.0;  // the tetrahedron with the origin
    volume += v;
    first += v * (a + b + c) / 4.0;
  }
  return std::abs(volume) > 0 ? Eigen::Vector3d(first / volume) : Bounds(mesh).center();
}

Eigen::Vector3d FaceNormal(const TriMesh& mesh, int f) {
  const Eigen::Vector3d n =
      (Corner(mesh, f, 1) - Corner(mesh, f, 0)).cross(Corner(mesh, f, 2) - Corner(mesh, f, 0));
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

}  // namespace geomatch
