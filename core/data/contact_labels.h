#pragma once
// Contact-map labels of one grasp (docs/PROTOCOL.md, "Contact labels"): with the hand at q, keypoint i is in
// contact when the nearest object point is closer than `threshold` (0.04 m, plain distance as
// the authors' code); the M = 20 object points nearest to it form its proximity map; the
// contact map is proximity x contact (N x 6); the nearest object point is keypoint i's
// ground-truth contact vertex (teacher forcing).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry/kd_tree.h"
#include "core/hand/keypoints.h"

namespace geomatch {

struct ContactLabels {
  std::array<bool, kNumKeypoints> in_contact{};
  std::array<int, kNumKeypoints> nearest{};           // object vertex nearest to each keypoint
  std::array<std::vector<int>, kNumKeypoints> proximity;  // the M nearest object vertices, closest first
  // The N x 6 contact map as 0/1 values.
  Eigen::MatrixXf Map(int num_points) const;
};

constexpr int kProximityPoints = 20;
constexpr double kContactThreshold = 0.04;  // m

// `object` is a k-d tree over the object cloud (object frame = world); keypoints in world.
ContactLabels ComputeContactLabels(const KdTree& object, const Eigen::Matrix<double, Eigen::Dynamic, 3>& keypoints,
                                   int m = kProximityPoints, double threshold = kContactThreshold);

// The labels of `count` grasps, cached on disk: read from `file` when it was written for the same
// `key` (which must identify everything the labels depend on: grasps, keypoints, object clouds,
// M, threshold) and count, else computed with `compute(i)` and written atomically. A missing,
// stale or damaged cache is recomputed; a cache that cannot be written is only a warning on
// stderr (read-only data sets still train). `from_cache`, if given, says which happened.
std::vector<ContactLabels> CachedContactLabels(const std::filesystem::path& file, const std::string& key, int count,
                                               const std::function<ContactLabels(int)>& compute,
                                               bool* from_cache = nullptr);

}  // namespace geomatch
