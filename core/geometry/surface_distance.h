#pragma once
// Signed distance to a closed mesh, approximated from a dense area-weighted surface sample with
// normals: the distance to the nearest sample, negative where the point lies behind the faces of
// its nearest few samples (inside). Good to a fraction of the sample spacing, which is what penetration
// penalties need; cheap to build (no voxel grid) and to query (one k-d tree lookup).
#include <cstdint>

#include "core/geometry/kd_tree.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/tri_mesh.h"

namespace geomatch {

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const TriMesh& mesh, int samples = 20000, uint64_t seed = 0);
  // Signed distance in metres (negative inside); `gradient`, if given, gets its unit gradient.
  double Signed(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  // The surface sample nearest to `p` and its outward normal.
  void Closest(const Eigen::Vector3d& p, Eigen::Vector3d* point, Eigen::Vector3d* normal) const;

 private:
  static constexpr int kSignSamples = 4;
  PointCloud surface_;
  KdTree tree_;
};

}  // namespace geomatch
