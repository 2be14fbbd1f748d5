#pragma once
// How far apart a hand's keypoints can be: for every pair (i, j), the least and greatest
// distance between keypoints i and j over the hand's joint space, estimated from joint
// configurations drawn within the URDF limits (each joint at either limit or uniform between;
// the base pose does not change distances). Prediction uses it to keep each AR step's contact
// where the hand can reach it given the contacts chosen before: two fingertips of a hand whose
// fingers cannot touch are never sent to one point, and a fingertip is never sent farther from
// the palm than the finger is long.
#include <Eigen/Core>
#include <cstdint>

#include "core/hand/keypoints.h"

namespace geomatch {

struct KeypointReach {
  Eigen::Matrix<double, kNumKeypoints, kNumKeypoints> min_m, max_m;  // symmetric; 0 on the diagonal

  // Whether keypoints i and j can be `d` metres apart, with `slack` metres of give either way.
  bool Admits(int i, int j, double d, double slack) const {
    return d >= min_m(i, j) - slack && d <= max_m(i, j) + slack;
  }
};

// `samples` configurations from a fixed seed, so the result is reproducible; the rest pose is
// always one of them. Throws geomatch::Error if the set does not have kNumKeypoints keypoints.
KeypointReach ComputeKeypointReach(const HandModel& hand, const KeypointSet& keypoints, int samples = 4096,
                                   uint64_t seed = 1);

}  // namespace geomatch
