#pragma once
// The contacts file, the input of `geomatch ik` (`geomatch contacts` writes one; the inspector
// opens them). One reader and one writer, here:
//   {"hand": "<name>"?, "object": "<name>"?,
//    "contacts": [[x, y, z] x 6],            world metres, one per keypoint in keypoint order
//    "normals":  [[x, y, z] x 6]?,           outward object normals there (targets move 5 mm out)
//    "flags":    [true|false x 6]?,          predicted "in contact"; false lowers the weight
//    "weights":  [w x 6]?}                   explicit weights (override the flags)
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/hand/keypoints.h"

namespace geomatch {

// Weight of a keypoint predicted as "no contact": it still guides the pose, but less.
constexpr double kNoContactWeight = 0.3;

struct ContactSet {
  std::string hand, object;  // empty when the file does not say
  Eigen::Matrix<double, kNumKeypoints, 3> points = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  Eigen::Matrix<double, kNumKeypoints, 3> normals = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  bool has_normals = false;
  std::vector<bool> flags = std::vector<bool>(kNumKeypoints, true);
  std::vector<double> weights = std::vector<double>(kNumKeypoints, 1.0);
};

// Throws geomatch::Error naming the file and the problem (count, non-finite, wrong type).
ContactSet ReadContacts(const std::filesystem::path& path);
void WriteContacts(const std::filesystem::path& path, const ContactSet& contacts);

}  // namespace geomatch
