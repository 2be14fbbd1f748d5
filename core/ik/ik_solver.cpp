#include "core/ik/ik_solver.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/common/error.h"
#include "core/hand/kinematics.h"
#include "core/ik/lm_options.h"
#include "core/ik/pose_variables.h"

namespace geomatch {
namespace {

using pose_variables::PoseAtParameters;
using pose_variables::PoseMaps;

// The object's signed distance at p as the problem reads it: its grid when it has one.
double ObjectDistance(const IkProblem& problem, const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) {
  return problem.object_grid ? problem.object_grid->Signed(p, gradient) : problem.object_surface->Signed(p, gradient);
}

struct PenaltyPoint {
  int link;
  Eigen::Vector3d p_link;
};

// All residuals of one IK problem over the blocks (free translation[3], quaternion[4],
// free joints[dof]).
class IkCost : public ceres::CostFunction {
 public:
  IkCost(const HandModel& hand, const std::vector<int>& links, const KeypointSet& keypoints,
         const IkProblem& problem, const std::vector<PenaltyPoint>& penalty, double penalty_weight,
         const PoseMaps& maps)
      : hand_(hand), links_(links), keypoints_(keypoints), problem_(problem), penalty_(penalty),
        penalty_weight_(penalty_weight), maps_(maps) {
    set_num_residuals(3 * kNumKeypoints + static_cast<int>(penalty.size()));
    *mutable_parameter_block_sizes() = {3, 4, hand.NumDof()};
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    PoseAtParameters pose(hand_, maps_, params);
    const auto& T = pose.T();
    for (int i = 0; i < kNumKeypoints; ++i) {
      const Eigen::Vector3d p = T[links_[i]] * keypoints_.keypoints[i].p_link;
      const double w = problem_.weights[i];
      const Eigen::Vector3d r = w * (p - problem_.targets.row(i).transpose());
      pose.EmitRows(3 * i, 3, r.data(), w * Eigen::Matrix3d::Identity(), links_[i], p, residuals, jacobians);
    }
    for (size_t j = 0; j < penalty_.size(); ++j) {
      const Eigen::Vector3d p = T[penalty_[j].link] * penalty_[j].p_link;
      Eigen::Vector3d gradient;
      const double d = ObjectDistance(problem_, p, &gradient);
      const int row = 3 * kNumKeypoints + static_cast<int>(j);
      if (d >= 0) {  // outside: zero residual, zero Jacobian row (most points, most of the time)
        const double zero = 0;
        pose.SetRows(row, 1, &zero, residuals, jacobians);
        continue;
      }
      const double r = -penalty_weight_ * d;
      pose.EmitRows(row, 1, &r, Eigen::MatrixXd(-penalty_weight_ * gradient.transpose()), penalty_[j].link, p,
                    residuals, jacobians);
    }
    return true;
  }

 private:
  const HandModel& hand_;
  const std::vector<int>& links_;
  const KeypointSet& keypoints_;
  const IkProblem& problem_;
  const std::vector<PenaltyPoint>& penalty_;
  double penalty_weight_;
  const PoseMaps& maps_;
};

}  // namespace

Eigen::Matrix<double, kNumKeypoints, 3> ContactTargets(const Eigen::Matrix<double, kNumKeypoints, 3>& points,
                                                       const Eigen::Matrix<double, kNumKeypoints, 3>& normals,
                                                       double offset) {
  Eigen::Matrix<double, kNumKeypoints, 3> targets = points;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const Eigen::Vector3d n = normals.row(i).transpose();
    if (n.norm() > 1e-12) targets.row(i) += offset * n.normalized().transpose();
  }
  return targets;
}

IkProblem ContactProblem(const Eigen::Matrix<double, kNumKeypoints, 3>& points,
                         const Eigen::Matrix<double, kNumKeypoints, 3>& normals) {
  IkProblem problem;
  problem.targets = ContactTargets(points, normals);
  problem.normals = normals;
  return problem;
}

IkSolver::IkSolver(const HandModel& hand, const KeypointSet& keypoints, IkOptions options)
    : hand_(hand), keypoints_(keypoints), options_(options) {
  ValidateKeypoints(keypoints_, hand_, "IK keypoints");
  if (!keypoints_.palm_center) {
    throw Error("IK keypoints for '" + hand.name() + "' have no palm_center (the start needs one)");
  }
  if (options_.restarts < 1) throw Error("IK needs at least one start");
  for (const auto& kp : keypoints_.keypoints) {
    if (kp.link == keypoints_.palm_center->link && palm_keypoint_ < 0) {
      palm_keypoint_ = static_cast<int>(keypoint_links_.size());
    }
    keypoint_links_.push_back(hand_.LinkIndex(kp.link));
  }
  const auto T = LinkTransforms(hand_, RestPose(hand_));
  palm_centre_rest_ = T[hand_.LinkIndex(keypoints_.palm_center->link)] * keypoints_.palm_center->p_link;
  keypoint_mean_rest_ = KeypointPositions(hand_, keypoints_, T).colwise().mean().transpose();
  // Sampled always: the penalty uses them when switched on, the diagnostics whenever there is
  // an object surface.
  penalty_points_ = SampleHandCloud(hand_, RestPose(hand_), options_.penetration_points, kHandCloudSeed + 1);
  if (options_.penetration && options_.depenetrate_points > 0) {
    dense_points_ = SampleHandCloud(hand_, RestPose(hand_), options_.depenetrate_points, kHandCloudSeed + 2);
  }
}

IkSolver::~IkSolver() = default;

Eigen::VectorXd IkSolver::InitialPose(const IkProblem& problem, double roll, bool palm_side) const {
  Eigen::Vector3d approach_hand = keypoint_mean_rest_ - palm_centre_rest_;
  const double reach = approach_hand.norm();
  approach_hand = reach > 1e-6 ? Eigen::Vector3d(approach_hand / reach) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d centroid = problem.targets.colwise().mean().transpose();
  // The palm faces the object: from the contacts' centroid towards the object centre. When the
  // contacts surround the centre that direction vanishes; then the hand comes from above.
  Eigen::Vector3d approach_world = -Eigen::Vector3d::UnitZ();
  if (problem.object_centre && (*problem.object_centre - centroid).norm() > 1e-3) {
    approach_world = (*problem.object_centre - centroid).normalized();
  }
  if (palm_side && problem.normals && palm_keypoint_ >= 0) {
    const Eigen::Vector3d n = problem.normals->row(palm_keypoint_).transpose();
    if (n.norm() > 1e-9) approach_world = -n.normalized();
  }
  const Eigen::Quaterniond align = Eigen::Quaterniond::FromTwoVectors(approach_hand, approach_world);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(roll, approach_world).toRotationMatrix() * align.toRotationMatrix();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = R;
  // Keypoints' centroid on the contacts' centroid.
  base.translation() = centroid - R * keypoint_mean_rest_;
  base.translation() = base.translation().cwiseMax(-options_.translation_bound).cwiseMin(options_.translation_bound);
  return MakePose(hand_, base, hand_.RestJoints());
}

Eigen::VectorXd IkSolver::FacingPose(const SurfaceDistance& surface, const Eigen::Vector3d& centre,
                                     const Eigen::Vector3d& viewpoint, double roll) const {
  Eigen::Vector3d entry;
  surface.Closest(viewpoint, &entry, nullptr);
  IkProblem problem;
  problem.targets.rowwise() = entry.transpose();
  problem.object_centre = centre;
  return InitialPose(problem, roll);
}

void SnapToSurface(const SurfaceDistance& surface, const Eigen::Matrix<double, Eigen::Dynamic, 3>& points,
                   Eigen::Matrix<double, kNumKeypoints, 3>* snapped, Eigen::Matrix<double, kNumKeypoints, 3>* normals) {
  for (int i = 0; i < kNumKeypoints; ++i) {
    Eigen::Vector3d p, n;
    surface.Closest(points.row(i).transpose(), &p, &n);
    snapped->row(i) = p.transpose();
    normals->row(i) = n.transpose();
  }
}

int IkSolver::ApproachCount(const IkProblem& problem) const {
  if (problem.start) return 1;
  return options_.palm_starts && problem.normals && palm_keypoint_ >= 0 ? 2 : 1;
}

int IkSolver::StartsPerApproach(const IkProblem& problem) const { return problem.start ? 1 : options_.restarts; }

IkResult IkSolver::Solve(const IkProblem& problem) const {
  return SolveStarts(problem, 0, StartsPerApproach(problem) * ApproachCount(problem));
}

std::vector<IkResult> IkSolver::SolveEachApproach(const IkProblem& problem) const {
  std::vector<IkResult> results;
  for (int a = 0; a < ApproachCount(problem); ++a) {
    results.push_back(SolveStarts(problem, a * options_.restarts, StartsPerApproach(problem)));
  }
  return results;
}

IkResult IkSolver::SolveStarts(const IkProblem& problem, int first, int count) const {
  const auto start_time = std::chrono::steady_clock::now();
  if (!problem.targets.allFinite()) throw Error("IK targets have non-finite values");
  if (problem.weights.size() != kNumKeypoints) {
    throw Error("IK needs " + std::to_string(kNumKeypoints) + " weights, got " + std::to_string(problem.weights.size()));
  }
  for (double w : problem.weights) {
    if (!std::isfinite(w) || w < 0) throw Error("IK weights must be finite and non-negative");
  }
  if (problem.start && (problem.start->size() != PoseSize(hand_) || !problem.start->allFinite())) {
    throw Error("IK start pose for '" + hand_.name() + "' must have " + std::to_string(PoseSize(hand_)) +
                " finite values, got " + std::to_string(problem.start->size()));
  }
  auto points_of = [](const HandCloud& cloud) {
    std::vector<PenaltyPoint> out;
    for (int i = 0; i < cloud.Size(); ++i) out.push_back({cloud.link[i], cloud.p_link.row(i).transpose()});
    return out;
  };
  const std::vector<PenaltyPoint> surface_points = points_of(penalty_points_);
  const std::vector<PenaltyPoint> no_points;
  const bool penalise = options_.penetration && problem.object_surface;
  const PoseMaps maps(hand_, options_.translation_bound);
  ceres::EigenQuaternionManifold quaternion_manifold;
  const ceres::Solver::Options solver_options =
      PoseSolverOptions(ceres::DENSE_NORMAL_CHOLESKY, options_.max_iterations, options_.min_damping, 1e-12);

  // One Levenberg-Marquardt solve of `cost` from q0; returns the pose and the final cost.
  auto solve = [&](IkCost& cost, const Eigen::VectorXd& q0, IkResult* result) {
    Eigen::Vector3d v;
    double quat[4];
    Eigen::VectorXd u;
    maps.ToParameters(hand_, q0, &v, quat, &u);
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem ceres_problem(problem_options);
    ceres_problem.AddResidualBlock(&cost, nullptr, v.data(), quat, u.data());
    ceres_problem.SetManifold(quat, &quaternion_manifold);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &ceres_problem, &summary);
    result->iterations += static_cast<int>(summary.iterations.size());
    return std::make_tuple(maps.FromParameters(hand_, v, quat, u), summary.final_cost,
                           std::string(ceres::TerminationTypeToString(summary.termination_type)));
  };
  // Keypoint errors and the deepest penetration of `points` at q.
  auto measure = [&](const Eigen::VectorXd& q, const std::vector<PenaltyPoint>& points, IkResult* r) {
    const auto T = LinkTransforms(hand_, q);
    const Eigen::VectorXd errors = (KeypointPositions(hand_, keypoints_, T) - problem.targets).rowwise().norm();
    r->rms_error = std::sqrt(errors.squaredNorm() / kNumKeypoints);
    r->max_error = errors.maxCoeff();
    r->max_penetration = 0;
    if (problem.object_surface) {
      for (const PenaltyPoint& p : points) {
        const Eigen::Vector3d x = T[p.link] * p.p_link;
        r->max_penetration = std::max(r->max_penetration, -ObjectDistance(problem, x));
      }
    }
  };

  IkCost cost(hand_, keypoint_links_, keypoints_, problem, penalise ? surface_points : no_points,
              options_.penetration_weight, maps);
  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  // Start s rolls the centroid approach (s < restarts) or the palm contact's approach (the next
  // restarts) by 360 s / restarts degrees.
  for (int s = first; s < first + count; ++s) {
    const int k = s % options_.restarts;
    const Eigen::VectorXd q0 =
        problem.start ? *problem.start : InitialPose(problem, 2 * M_PI * k / options_.restarts, s >= options_.restarts);
    const auto [q, final_cost, termination] = solve(cost, q0, &best);
    best.starts = s - first + 1;
    if (final_cost < best_cost) {
      best_cost = final_cost;
      best.q = q;
      best.best_start = s;
      best.palm_approach = s >= options_.restarts;
      best.termination = termination;
      measure(q, surface_points, &best);
    }
    if (best.max_error < options_.stop_error && (!penalise || best.max_penetration < 1e-3)) break;
  }
  if (penalise && dense_points_.Size() > 0) {
    const std::vector<PenaltyPoint> dense = points_of(dense_points_);
    measure(best.q, dense, &best);
    if (best.max_penetration > options_.depenetrate_above) {
      IkCost strong(hand_, keypoint_links_, keypoints_, problem, dense, options_.depenetrate_weight, maps);
      const auto [q, final_cost, termination] = solve(strong, best.q, &best);
      best.q = q;
      best.termination = termination;
      best.depenetrated = true;
      measure(q, dense, &best);
    }
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return best;
}

}  // namespace geomatch
