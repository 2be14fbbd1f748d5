#pragma once
// Ray casting against triangle meshes (picking in the inspector).
#include <optional>

#include "core/geometry/tri_mesh.h"

namespace geomatch {

struct RayHit {
  int face = -1;
  double distance = 0;          // along the unit ray direction, metres
  Eigen::Vector3d point;        // same frame as the mesh
};

// Nearest hit of the ray origin + s * direction (s > 0) with the mesh, if any. Möller-Trumbore,
// both faces of each triangle count.
std::optional<RayHit> IntersectRay(const TriMesh& mesh, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction);

}  // namespace geomatch
