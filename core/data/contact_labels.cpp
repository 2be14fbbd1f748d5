#include "core/data/contact_labels.h"

#include <cmath>

#include "core/common/error.h"

namespace geomatch {

Eigen::MatrixXf ContactLabels::Map(int num_points) const {
  Eigen::MatrixXf map = Eigen::MatrixXf::Zero(num_points, kNumKeypoints);
  for (int i = 0; i < kNumKeypoints; ++i) {
    if (!in_contact[i]) continue;
    for (int v : proximity[i]) map(v, i) = 1;
  }
  return map;
}

ContactLabels ComputeContactLabels(const KdTree& object, const Eigen::Matrix<double, Eigen::Dynamic, 3>& keypoints,
                                   int m, double threshold) {
  if (keypoints.rows() != kNumKeypoints) {
    throw Error("contact labels need " + std::to_string(kNumKeypoints) + " keypoints, got " +
                std::to_string(keypoints.rows()));
  }
  if (!keypoints.allFinite()) throw Error("contact labels: keypoints have non-finite values");
  if (m < 1 || m > object.Size()) throw Error("contact labels: M must be within 1.." + std::to_string(object.Size()));
  ContactLabels labels;
  for (int i = 0; i < kNumKeypoints; ++i) {
    std::vector<double> d2;
    labels.proximity[i] = object.Nearest(keypoints.row(i).transpose(), m, &d2);
    labels.nearest[i] = labels.proximity[i][0];
    labels.in_contact[i] = std::sqrt(d2[0]) < threshold;
  }
  return labels;
}

}  // namespace geomatch
