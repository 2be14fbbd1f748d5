#pragma once
// A signed distance field on a regular grid over an object (metres, object frame): each node
// holds SurfaceDistance's value there, computed the first time a query needs it and kept (a
// solve touches a few thousand of the 10^5 nodes, so building the whole grid up front cost more
// than the solves it served), and queries interpolate trilinearly: O(1) value and gradient
// queries, smooth enough for gradient-based optimisation (grasp synthesis evaluates thousands
// of hand points per solver iteration; the IK's penetration term, 128 to 600 per evaluation).
// Outside the grid the value grows with the distance to the grid box, so far points still pull
// towards the object. Queries may come from several threads at once.
#include <Eigen/Core>
#include <atomic>
#include <memory>

#include "core/geometry/surface_distance.h"

namespace geomatch {

class SdfGrid {
 public:
  // Covers the mesh bounds plus `margin` on each side with cells of about `cell` metres, at
  // most `max_cells` along any axis (the cell grows for large objects). `distance` must outlive
  // the grid.
  SdfGrid(const TriMesh& mesh, const SurfaceDistance& distance, double cell = 0.003, double margin = 0.03,
          int max_cells = 96);
  // Signed distance (negative inside) and, if asked, its gradient (not normalised).
  double Signed(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;
  const Eigen::Vector3i& size() const { return size_; }
  double cell() const { return cell_; }
  const Eigen::Vector3d& origin() const { return origin_; }  // node (0, 0, 0)
  // Nodes whose value has been computed so far.
  long computed_nodes() const { return computed_.load(std::memory_order_relaxed); }

 private:
  double At(int x, int y, int z) const;  // the node's value, computed on first use
  const SurfaceDistance& distance_;
  Eigen::Vector3d origin_;
  Eigen::Vector3i size_;  // nodes per axis
  double cell_ = 0;
  std::unique_ptr<std::atomic<float>[]> values_;  // NaN until computed
  mutable std::atomic<long> computed_{0};
};

}  // namespace geomatch
