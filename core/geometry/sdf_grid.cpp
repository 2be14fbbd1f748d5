#include "core/geometry/sdf_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/error.h"

namespace geomatch {

SdfGrid::SdfGrid(const TriMesh& mesh, const SurfaceDistance& distance, double cell, double margin, int max_cells)
    : distance_(distance) {
  if (mesh.NumFaces() == 0) throw Error("cannot build a distance field of an empty mesh");
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose() - Eigen::Vector3d::Constant(margin);
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose() + Eigen::Vector3d::Constant(margin);
  cell_ = std::max(cell, (hi - lo).maxCoeff() / max_cells);
  origin_ = lo;
  for (int a = 0; a < 3; ++a) size_[a] = static_cast<int>(std::ceil((hi[a] - lo[a]) / cell_)) + 1;
  const size_t nodes = static_cast<size_t>(size_.x()) * size_.y() * size_.z();
  values_ = std::make_unique<std::atomic<float>[]>(nodes);
  for (size_t k = 0; k < nodes; ++k) values_[k].store(std::numeric_limits<float>::quiet_NaN(), std::memory_order_relaxed);
}

double SdfGrid::At(int x, int y, int z) const {
  std::atomic<float>& slot = values_[(static_cast<size_t>(z) * size_.y() + y) * size_.x() + x];
  float v = slot.load(std::memory_order_relaxed);
  if (std::isnan(v)) {  // first use of this node (two threads may both compute it: the same value)
    v = static_cast<float>(distance_.Signed(origin_ + cell_ * Eigen::Vector3d(x, y, z)));
    slot.store(v, std::memory_order_relaxed);
    computed_.fetch_add(1, std::memory_order_relaxed);
  }
  return v;
}

double SdfGrid::Signed(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  // Clamp into the grid; the part of p outside it adds its distance to the grid box.
  const Eigen::Vector3d g = (p - origin_) / cell_;
  const Eigen::Vector3d limit = (size_ - Eigen::Vector3i::Ones()).cast<double>();
  const Eigen::Vector3d gc = g.cwiseMax(0.0).cwiseMin(limit);
  const Eigen::Vector3d outside = (g - gc) * cell_;
  Eigen::Vector3i i0;
  Eigen::Vector3d f;
  for (int a = 0; a < 3; ++a) {
    i0[a] = std::min(static_cast<int>(std::floor(gc[a])), size_[a] - 2);
    f[a] = gc[a] - i0[a];
  }
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) c[dz][dy][dx] = At(i0.x() + dx, i0.y() + dy, i0.z() + dz);
  const double fx = f.x(), fy = f.y(), fz = f.z();
  const double c00 = c[0][0][0] * (1 - fx) + c[0][0][1] * fx, c01 = c[0][1][0] * (1 - fx) + c[0][1][1] * fx;
  const double c10 = c[1][0][0] * (1 - fx) + c[1][0][1] * fx, c11 = c[1][1][0] * (1 - fx) + c[1][1][1] * fx;
  const double c0 = c00 * (1 - fy) + c01 * fy, c1 = c10 * (1 - fy) + c11 * fy;
  const double inside_value = c0 * (1 - fz) + c1 * fz;
  const double out = outside.norm();
  if (gradient) {
    if (out > 0) {
      *gradient = outside / out;
    } else {
      const double dx0 = (c[0][0][1] - c[0][0][0]) * (1 - fy) + (c[0][1][1] - c[0][1][0]) * fy;
      const double dx1 = (c[1][0][1] - c[1][0][0]) * (1 - fy) + (c[1][1][1] - c[1][1][0]) * fy;
      const double dy0 = (c01 - c00), dy1 = (c11 - c10);
      *gradient = Eigen::Vector3d(dx0 * (1 - fz) + dx1 * fz, dy0 * (1 - fz) + dy1 * fz, c1 - c0) / cell_;
    }
  }
  return inside_value + out;
}

}  // namespace geomatch
