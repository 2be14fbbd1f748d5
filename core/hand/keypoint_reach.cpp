#include "core/hand/keypoint_reach.h"

#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/hand/kinematics.h"

namespace geomatch {

KeypointReach ComputeKeypointReach(const HandModel& hand, const KeypointSet& keypoints, int samples, uint64_t seed) {
  if (static_cast<int>(keypoints.keypoints.size()) != kNumKeypoints) {
    throw Error("keypoint reach of '" + hand.name() + "': " + std::to_string(keypoints.keypoints.size()) +
                " keypoints, want " + std::to_string(kNumKeypoints));
  }
  KeypointReach reach;
  reach.min_m.setConstant(std::numeric_limits<double>::infinity());
  reach.max_m.setZero();
  const Eigen::VectorXd lower = hand.LowerLimits(), upper = hand.UpperLimits();
  Eigen::VectorXd q = RestPose(hand);
  Rng rng(seed);
  for (int s = 0; s < std::max(1, samples); ++s) {
    if (s > 0) {
      for (int d = 0; d < hand.NumDof(); ++d) {
        // A third of the draws at either limit: the extreme distances lie at corners of the
        // joint box, which uniform draws alone reach poorly when a chain has several joints.
        const double u = rng.Uniform();
        const double f = u < 1.0 / 3 ? 0.0 : u < 2.0 / 3 ? 1.0 : rng.Uniform();
        q[kPoseJoints + d] = lower[d] + f * (upper[d] - lower[d]);
      }
    }
    const auto p = KeypointPositions(hand, keypoints, LinkTransforms(hand, q));
    for (int i = 0; i < kNumKeypoints; ++i) {
      for (int j = i + 1; j < kNumKeypoints; ++j) {
        const double d = (p.row(i) - p.row(j)).norm();
        reach.min_m(i, j) = std::min(reach.min_m(i, j), d);
        reach.max_m(i, j) = std::max(reach.max_m(i, j), d);
      }
    }
  }
  for (int i = 0; i < kNumKeypoints; ++i) {
    reach.min_m(i, i) = reach.max_m(i, i) = 0;
    for (int j = 0; j < i; ++j) {
      reach.min_m(i, j) = reach.min_m(j, i);
      reach.max_m(i, j) = reach.max_m(j, i);
    }
  }
  return reach;
}

}  // namespace geomatch
