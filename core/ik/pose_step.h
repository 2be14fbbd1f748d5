#pragma once
// The pose step shared by GeoMatch's prediction and the random-contacts baseline (docs/PROTOCOL.md,
// "Inverse kinematics" and "Touch choice"): IK for every contact chain of a grasp, then the pose
// that touches the object best. With `each_approach`, every IK approach's best start competes
// (IkSolver::SolveEachApproach); without it, each chain keeps IkSolver::Solve's lowest-cost pose.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "core/geometry/sdf_grid.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/tri_mesh.h"
#include "core/ik/grasp_touch.h"
#include "core/ik/ik_solver.h"

namespace geomatch {

// One chain of contacts to reach, in the object's frame (metres): one per keypoint.
struct ContactChain {
  Eigen::Matrix<double, kNumKeypoints, 3> contacts, normals;
  std::vector<double> weights = std::vector<double>(kNumKeypoints, 1.0);  // IK weight per keypoint
};

struct PoseStepObject {
  const SurfaceDistance* surface = nullptr;  // the penetration term and the touch choice
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // the IK starts face it
  const SdfGrid* grid = nullptr;             // optional: that surface on a grid, for the penetration term
};

// The penetration term's grid cell (m).
inline constexpr double kPenetrationGridCell = 0.003;

// What the pose step reads of an object, made once per object: its surface distance, that
// distance on a kPenetrationGridCell grid for IK's penetration term, and its bounds' centre.
// predict, baseline and their benchmarks all make it here (the touch meter, which also needs
// the hand, takes `surface`).
struct PoseStepScene {
  explicit PoseStepScene(const TriMesh& mesh);
  SurfaceDistance surface;
  SdfGrid grid;
  Eigen::Vector3d centre;
  // The view IK reads: with the grid, or with the surface's tree search alone.
  PoseStepObject Object(bool use_grid = true) const { return {&surface, centre, use_grid ? &grid : nullptr}; }
};

struct ChosenPose {
  size_t chain = 0;      // index into the chains
  IkResult ik;           // the chosen pose's solve
  GraspTouch touch;      // its touch (measured only when a TouchMeter was given)
  double ik_seconds = 0; // summed over every chain's solve
};

// `chains` must not be empty. Without a TouchMeter, the first pose is kept (one chain, one
// approach: nothing to choose between).
ChosenPose SolveAndChoose(const IkSolver& solver, const TouchMeter* touch, const std::vector<ContactChain>& chains,
                          const PoseStepObject& object, bool each_approach);

// The best of the first k chains for each k of `tries` (ascending, within 1..chains.size()),
// from one solve of each chain: entry i is what SolveAndChoose would give for the first tries[i]
// chains alone, and its ik_seconds counts those chains' solves only. This is how a grasp's
// success against its number of tries is measured at equal effort (demo --tries).
std::vector<ChosenPose> SolveAndChooseFirst(const IkSolver& solver, const TouchMeter* touch,
                                            const std::vector<ContactChain>& chains, const PoseStepObject& object,
                                            bool each_approach, const std::vector<size_t>& tries);

// SolveAndChoose for each grasp's chains, on up to `threads` threads (each grasp is one task; the
// solver, touch meter and object are only read, and the grid computes a node the same way on any
// thread), so the poses do not depend on `threads`. Results in the order of `grasps`; the first
// grasp's error, if any, is rethrown after every thread has stopped.
std::vector<ChosenPose> SolveAndChooseEach(const IkSolver& solver, const TouchMeter* touch,
                                           const std::vector<std::vector<ContactChain>>& grasps,
                                           const PoseStepObject& object, bool each_approach, int threads);
// The same with SolveAndChooseFirst's choice per grasp: result[g][i] for the first tries[i] chains.
std::vector<std::vector<ChosenPose>> SolveAndChooseEachFirst(const IkSolver& solver, const TouchMeter* touch,
                                                             const std::vector<std::vector<ContactChain>>& grasps,
                                                             const PoseStepObject& object, bool each_approach,
                                                             const std::vector<size_t>& tries, int threads);

}  // namespace geomatch
