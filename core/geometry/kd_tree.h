#pragma once
// Nearest-neighbour queries over a fixed point set (nanoflann k-d tree), hidden behind a small
// interface so nanoflann's headers stay in one translation unit.
#include <memory>
#include <vector>

#include "core/geometry/point_cloud.h"

namespace geomatch {

class KdTree {
 public:
  explicit KdTree(const Points& points);  // keeps a copy; points are N x 3
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  // Indices of the k nearest points, closest first (ties broken by the tree, deterministically).
  // `squared_distances`, if given, receives their squared distances.
  std::vector<int> Nearest(const Eigen::Vector3d& query, int k,
                           std::vector<double>* squared_distances = nullptr) const;
  int NearestOne(const Eigen::Vector3d& query, double* squared_distance = nullptr) const;
  int Size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geomatch
