#include "core/geometry/kd_tree.h"

#include <algorithm>
#include <nanoflann.hpp>

namespace geomatch {

struct KdTree::Impl {
  using Adaptor = nanoflann::KDTreeEigenMatrixAdaptor<Points, 3, nanoflann::metric_L2_Simple>;
  explicit Impl(const Points& p) : points(p), tree(3, std::cref(points), 16) {}
  Points points;
  Adaptor tree;
};

KdTree::KdTree(const Points& points) : impl_(std::make_unique<Impl>(points)) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

int KdTree::Size() const { return static_cast<int>(impl_->points.rows()); }

std::vector<int> KdTree::Nearest(const Eigen::Vector3d& query, int k,
                                 std::vector<double>* squared_distances) const {
  k = std::min(k, Size());
  std::vector<Impl::Adaptor::IndexType> index(k);
  std::vector<double> d2(k);
  if (k > 0) impl_->tree.query(query.data(), k, index.data(), d2.data());
  if (squared_distances) *squared_distances = d2;
  return std::vector<int>(index.begin(), index.end());
}

int KdTree::NearestOne(const Eigen::Vector3d& query, double* squared_distance) const {
  std::vector<double> d2;
  const std::vector<int> idx = Nearest(query, 1, &d2);
  if (squared_distance) *squared_distance = d2.empty() ? 0 : d2[0];
  return idx.empty() ? -1 : idx[0];
}

}  // namespace geomatch
