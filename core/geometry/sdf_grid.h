#pragma once
// A signed distance field on a regular grid over an object (metres, object frame), sampled from
// SurfaceDistance once and then read by trilinear interpolation: O(1) value and gradient
// queries, smooth enough for gradient-based optimisation (grasp synthesis evaluates thousands
// of hand points per solver iteration). Outside the grid the value grows with the distance to
// the grid box, so far points still pull towards the object.
#include <Eigen/Core>
#include <vector>

#include "core/geometry/surface_distance.h"

namespace geomatch {

class SdfGrid {
 public:
  // Covers the mesh bounds plus `margin` on each side with cells of about `cell` metres, at
  // most `max_cells` along any axis (the cell grows for large objects).
  SdfGrid(const TriMesh& mesh, const SurfaceDistance& distance, double cell = 0.003, double margin = 0.03,
          int max_cells = 96);
  // Signed distance (negative inside) and, if asked, its gradient (not normalised).
  double Signed(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  const Eigen::Vector3i& size() const { return size_; }
  double cell() const { return cell_; }

 private:
  double At(int x, int y, int z) const { return values_[(static_cast<size_t>(z) * size_.y() + y) * size_.x() + x]; }
  Eigen::Vector3d origin_;
  Eigen::Vector3i size_;  // nodes per axis
  double cell_ = 0;
  std::vector<float> values_;
};

}  // namespace geomatch
