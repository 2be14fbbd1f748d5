#pragma once
// The baselines of the paper's Table 1, run in the same harness as GeoMatch (same IK, same
// shake test), so success rates compare like with like:
//   random contacts + IK   six object surface points drawn at random, one per keypoint, then
//                          the IK GeoMatch's predictions go through (penetration term on);
//   approach and close     palm towards the object from a random side (the IK start), moved back
//                          until no hand point is inside the object, then every joint turned in
//                          its closing direction until its links touch the object or the joint
//                          limit stops it (GraspIt's auto-grasp, AdaGrasp's initial grasp);
//   true contacts + IK     the contacts a data set's grasp makes, as the network is taught them,
//                          through the same IK: what a perfect contact predictor would reach.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/geometry/sdf_grid.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"

namespace geomatch {

struct BaselineObject {
  const SurfaceDistance* surface = nullptr;  // signed distance and normals of the object
  const PointCloud* cloud = nullptr;         // surface samples with normals (random contacts)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  const SdfGrid* grid = nullptr;             // optional: that distance on a grid, for IK's penetration term
};

struct BaselineGrasp {
  Eigen::VectorXd q;                                   // MultiDex layout
  Eigen::Matrix<double, kNumKeypoints, 3> contacts;    // the points aimed at (random) or reached
  int candidate = 0;                                   // which of the tries was kept
  int tries = 1;                                       // how many tries it was the best of
  double seconds = 0;
};

// "random" or "approach"; throws geomatch::Error on other names.
enum class BaselineMethod { kRandomContacts, kApproachAndClose };
BaselineMethod BaselineMethodFromName(const std::string& name);
const char* BaselineMethodName(BaselineMethod method);

// `count` grasps, seeded: grasp g uses seed (seed, g), so any one can be reproduced alone.
// With `candidates` C > 1, each grasp is the best-touching (TouchesBetter) of C tries, the
// first of which is the C = 1 grasp: the selection GeoMatch's predict --candidates applies.
// With `approach_by_touch` (as predict's default --approach-choice touch), a random-contact try's
// IK gives a pose per approach (IkSolver::SolveEachApproach) and those compete by touch too;
// without it, the try keeps IkSolver::Solve's lowest-cost pose.
// With `tries` (ascending, the last at most `candidates`), each grasp instead gives one result per
// entry k, the best of its first k tries (SolveAndChooseFirst), grasp-major: the k = candidates
// result is the grasp without `tries`, and the k = 1 one the grasp with candidates 1.
std::vector<BaselineGrasp> BaselineGrasps(BaselineMethod method, const HandModel& hand, const KeypointSet& keypoints,
                                          const BaselineObject& object, int count, uint64_t seed, int candidates = 1,
                                          bool approach_by_touch = true, const std::vector<size_t>& tries = {});

// True contacts + IK, one grasp per pose in `grasp_poses` (a data set's kept grasps on this
// object): keypoint i's contact is the object.cloud point nearest to it at that pose, flagged when
// closer than kContactThreshold (core/data/contact_labels.h: the AR modules' teacher-forcing
// targets and the flags they learn). The chain goes through GeoMatch's pose step with one try
// (SolveAndChooseFirst), unflagged keypoints weighted kNoContactWeight as predict weighs them, so
// the result is what a network that predicted these contacts and flags exactly would get.
std::vector<BaselineGrasp> TrueContactGrasps(const HandModel& hand, const KeypointSet& keypoints,
                                             const BaselineObject& object,
                                             const std::vector<Eigen::VectorXd>& grasp_poses,
                                             bool approach_by_touch = true);

}  // namespace geomatch
