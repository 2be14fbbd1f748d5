#pragma once
// Inverse kinematics from contact targets (docs/PROTOCOL.md, "Inverse kinematics"): a bounded nonlinear
// least-squares problem solved with Ceres (Levenberg-Marquardt, exact Jacobians):
//   variables  root translation t (each component within +-translation_bound, metres), root
//              rotation (unit quaternion on its manifold), joint angles within URDF limits
//              (mimic joints independent, as in the data set); the bounds hold by construction
//              (x = mid + half sin u, see ik_solver.cpp), so no solver step can leave them;
//   residuals  w_i (keypoint_i(q) - target_i), 6 x 3; optionally w_pen * max(0, -sdf(p)) for
//              sampled hand surface points p, which pushes the hand out of the object.
// A solve runs from heuristic starts (palm centre facing the object, joints at rest) rolled about
// the approach axis, keeping the best: the approach from the contacts' centroid towards the
// object centre and, when the contacts have normals and a keypoint is on the palm, the approach
// against the normal at the palm keypoint's contact.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/sdf_grid.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"

namespace geomatch {

struct IkOptions {
  int restarts = 4;              // starts per approach, rolled 360/restarts degrees apart
  // A second approach, when the problem has normals and a keypoint sits on the palm: against the
  // normal at the palm keypoint's contact. The centroid approach is arbitrary when the contacts
  // surround the object centre; measured on real hands (IK from the keypoint contacts of 64
  // synthesised grasps that hold): 30 of 64 poses held with the centroid starts alone, 40 with both.
  bool palm_starts = true;
  int max_iterations = 60;       // per start
  double min_damping = 1e-2;     // Ceres min_lm_diagonal: damping floor of every direction
  double translation_bound = 0.5;
  double stop_error = 2e-4;      // metres: a start this good ends the search early
  bool penetration = false;      // penalise hand points inside the object (needs an object)
  double penetration_weight = 3.0;
  int penetration_points = 128;  // hand cloud points used by the penalty
  // With the penalty on: when the best start still has a hand point (of a denser cloud) deeper
  // than `depenetrate_above` inside the object, one more solve from it with that cloud and a
  // stronger penalty. The sparse penalty misses links that pass between its points (measured on
  // real hands: most predicted grasps that failed the shake test started over 1 cm inside).
  int depenetrate_points = 600;
  double depenetrate_weight = 30.0;
  double depenetrate_above = 0.008;  // m: near the shake test's 1 cm start limit
};

struct IkProblem {
  Eigen::Matrix<double, kNumKeypoints, 3> targets;   // world, metres
  std::vector<double> weights = std::vector<double>(kNumKeypoints, 1.0);
  // The object: its centre orients the start (the palm faces it); its surface feeds the
  // penetration penalty. Without one, the start faces the targets' centroid from `approach`.
  std::optional<Eigen::Vector3d> object_centre;
  const SurfaceDistance* object_surface = nullptr;
  // The same surface's distance field on a grid (built over object_surface): when given, the
  // penetration term and the penetration it reports read it, about 70 times faster than the
  // tree search (bench_ik SdfGrid/*), and smooth, so the penalty's Jacobian is its true derivative.
  // Build it with margin kPenetrationGridMargin: the term reads negative values only.
  const SdfGrid* object_grid = nullptr;
  // Outward object normals at the contacts. With them, when a keypoint sits on the palm, the
  // starts also come in against the normal at that keypoint's contact (the palm faces it there).
  std::optional<Eigen::Matrix<double, kNumKeypoints, 3>> normals;
  // A pose (MultiDex layout) to solve from instead of the heuristic starts: then one start, one
  // approach. For a caller that knows roughly how the hand holds (a grasp's own pose).
  std::optional<Eigen::VectorXd> start;
};

// The margin (m) of the distance grid the penetration term reads (IkProblem::object_grid). The
// term and the penetration IK reports use only the field's negative values, and past the margin
// the grid's field stays positive (its boundary value plus the distance to the grid box), as the
// tree's is there. SdfGrid's default 3 cm margin made a predict compute most of its 10^5 nodes
// (one tree search each) for hand points that were outside anyway; 6 mm, two cells, halves that
// (bench_predict). The nodes move with the grid's corner, so IK's values inside shift within
// the interpolation's own error.
constexpr double kPenetrationGridMargin = 0.006;

struct IkResult {
  Eigen::VectorXd q;                 // MultiDex layout
  double rms_error = 0;              // metres, over the 6 keypoints (unweighted)
  double max_error = 0;              // metres
  double max_penetration = 0;        // metres, of the penalised hand points (0 without object)
  bool depenetrated = false;         // the dense depenetration solve ran
  int iterations = 0;                // over all starts
  int starts = 0;                    // starts run
  int best_start = 0;
  bool palm_approach = false;        // the best start came in against the palm contact's normal
  double seconds = 0;
  std::string termination;           // Ceres's reason for the best start
};

class IkSolver {
 public:
  // Throws geomatch::Error if the keypoint set does not fit the hand or has no palm centre.
  IkSolver(const HandModel& hand, const KeypointSet& keypoints, IkOptions options = {});
  ~IkSolver();

  // The lowest-cost start of all. Throws geomatch::Error on non-finite targets or weights, or a
  // wrong weight count.
  IkResult Solve(const IkProblem& problem) const;
  // The lowest-cost start of each approach that runs (the centroid's first, then the palm
  // contact's), each solved as Solve solves its starts: for a caller that chooses between the
  // approaches by something other than cost (predict --approach-choice touch); each result's
  // palm_approach says which it is.
  std::vector<IkResult> SolveEachApproach(const IkProblem& problem) const;
  // The heuristic start with roll `roll` (radians) about the approach direction: from the
  // contacts' centroid towards the object centre, or with `palm_side`, against the normal at the
  // palm keypoint's contact (needs normals and a palm keypoint, else the same as without).
  Eigen::VectorXd InitialPose(const IkProblem& problem, double roll, bool palm_side = false) const;

  // The start pose facing `surface` (centred at `centre`) at the surface point nearest to
  // `viewpoint`: where a hand coming from that side would begin.
  Eigen::VectorXd FacingPose(const SurfaceDistance& surface, const Eigen::Vector3d& centre,
                             const Eigen::Vector3d& viewpoint, double roll) const;
  const HandModel& hand() const { return hand_; }

 private:
  // 1, or 2 when the palm contact's approach runs too (1 with a given start).
  int ApproachCount(const IkProblem& problem) const;
  // options_.restarts, or 1 with a given start (IkProblem::start).
  int StartsPerApproach(const IkProblem& problem) const;
  // Starts first .. first + count - 1 (with the early stop), then the depenetration solve.
  IkResult SolveStarts(const IkProblem& problem, int first, int count) const;

  const HandModel& hand_;
  KeypointSet keypoints_;
  IkOptions options_;
  std::vector<int> keypoint_links_;
  int palm_keypoint_ = -1;  // the keypoint on the palm centre's link, if any
  HandCloud penalty_points_, dense_points_;
  Eigen::Vector3d palm_centre_rest_;    // base frame, rest pose
  Eigen::Vector3d keypoint_mean_rest_;  // base frame, rest pose
};

// Contacts as the predictor writes them, turned into IK targets: each point pushed
// `offset` metres out along its normal (docs/PROTOCOL.md: 5 mm).
Eigen::Matrix<double, kNumKeypoints, 3> ContactTargets(const Eigen::Matrix<double, kNumKeypoints, 3>& points,
                                                       const Eigen::Matrix<double, kNumKeypoints, 3>& normals,
                                                       double offset = 0.005);

// The problem for predicted contacts with outward normals: those targets, and the normals for
// the palm starts (weights 1, no object; the caller adds those).
IkProblem ContactProblem(const Eigen::Matrix<double, kNumKeypoints, 3>& points,
                         const Eigen::Matrix<double, kNumKeypoints, 3>& normals);

// Each point moved to the nearest surface sample, with that sample's outward normal: test
// contacts from a pose's keypoints.
void SnapToSurface(const SurfaceDistance& surface, const Eigen::Matrix<double, Eigen::Dynamic, 3>& points,
                   Eigen::Matrix<double, kNumKeypoints, 3>* snapped, Eigen::Matrix<double, kNumKeypoints, 3>* normals);

}  // namespace geomatch
