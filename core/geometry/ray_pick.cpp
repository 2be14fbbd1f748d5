#include "core/geometry/ray_pick.h"

namespace geomatch {

std::optional<RayHit> IntersectRay(const TriMesh& mesh, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction) {
  const Eigen::Vector3d d = direction.normalized();
  std::optional<RayHit> best;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d e1 = Eigen::Vector3d(mesh.vertices.row(mesh.faces(f, 1))) - a;
    const Eigen::Vector3d e2 = Eigen::Vector3d(mesh.vertices.row(mesh.faces(f, 2))) - a;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Eigen::Vector3d t = origin - a;
    const double u = t.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = t.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double s = e2.dot(q) / det;
    if (s <= 0 || (best && s >= best->distance)) continue;
    best = RayHit{f, s, origin + s * d};
  }
  return best;
}

}  // namespace geomatch
