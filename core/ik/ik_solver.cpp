#include "core/ik/ik_solver.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/common/error.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

using RowJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

// d(R p)/d(x, y, z, w) for a unit quaternion (Eigen's coefficient order), 3 x 4.
Eigen::Matrix<double, 3, 4> RotatedPointJacobian(const Eigen::Quaterniond& q, const Eigen::Vector3d& p) {
  const Eigen::Vector3d v = q.vec();
  const double w = q.w();
  Eigen::Matrix3d p_cross;
  p_cross << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  Eigen::Matrix<double, 3, 4> J;
  J.leftCols<3>() = -2 * w * p_cross + 2 * (v.dot(p) * Eigen::Matrix3d::Identity() + v * p.transpose() - 2 * p * v.transpose());
  J.col(3) = 2 * v.cross(p);
  return J;
}

// Bounded variables as smooth functions of free ones, x = mid + half * sin(u): joint angles within
// their URDF limits, the root translation within +-translation_bound. Every step then stays in
// bounds without Ceres's projected line search, which stalls when a redundant joint (a finger's
// abduction, say) reaches its limit first (measured: shadowhand round trip 53% with Ceres box
// bounds, 100% with this map, same damping).
struct BoundedMap {
  Eigen::VectorXd mid, half;  // half == 0: no usable range (fixed or unlimited), u is x itself

  BoundedMap(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
    mid = 0.5 * (lower + upper);
    half = 0.5 * (upper - lower);
    for (int d = 0; d < half.size(); ++d) {
      if (!(half[d] > 0) || !std::isfinite(half[d])) {
        half[d] = 0;
        mid[d] = 0;
      }
    }
  }
  double Angle(int d, double u) const { return half[d] > 0 ? mid[d] + half[d] * std::sin(u) : u; }
  double Slope(int d, double u) const { return half[d] > 0 ? half[d] * std::cos(u) : 1.0; }
  // Starts strictly inside the range, where the slope is not zero.
  double Free(int d, double angle) const {
    if (!(half[d] > 0)) return angle;
    return std::asin(std::clamp((angle - mid[d]) / half[d], -0.95, 0.95));
  }
  Eigen::VectorXd Values(const Eigen::VectorXd& u) const {
    Eigen::VectorXd a(u.size());
    for (int d = 0; d < u.size(); ++d) a[d] = Angle(d, u[d]);
    return a;
  }
  Eigen::VectorXd Slopes(const Eigen::VectorXd& u) const {
    Eigen::VectorXd a(u.size());
    for (int d = 0; d < u.size(); ++d) a[d] = Slope(d, u[d]);
    return a;
  }
  Eigen::VectorXd Frees(const Eigen::VectorXd& x) const {
    Eigen::VectorXd u(x.size());
    for (int d = 0; d < x.size(); ++d) u[d] = Free(d, x[d]);
    return u;
  }
};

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
         const BoundedMap& translation_map, const BoundedMap& joint_map)
      : hand_(hand), links_(links), keypoints_(keypoints), problem_(problem), penalty_(penalty),
        penalty_weight_(penalty_weight), translation_map_(translation_map), joint_map_(joint_map) {
    set_num_residuals(3 * kNumKeypoints + static_cast<int>(penalty.size()));
    *mutable_parameter_block_sizes() = {3, 4, hand.NumDof()};
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> v(params[0]);
    const Eigen::Vector3d t = translation_map_.Values(v);
    const Eigen::Vector3d t_slope = translation_map_.Slopes(v);
    const Eigen::Quaterniond quat(params[1][3], params[1][0], params[1][1], params[1][2]);
    const Eigen::Map<const Eigen::VectorXd> u(params[2], hand_.NumDof());
    const Eigen::VectorXd joints = joint_map_.Values(u);
    const Eigen::VectorXd slope = joint_map_.Slopes(u);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = t;
    base.linear() = quat.normalized().toRotationMatrix();
    const auto T = LinkTransforms(hand_, MakePose(hand_, base, joints));
    Eigen::Matrix<double, 3, Eigen::Dynamic> J_joints(3, hand_.NumDof());

    // One residual row block: value `r` (rows x 1) with d r / d p_world = `dr_dp` (rows x 3).
    auto emit = [&](int row, int rows, const double* r, const Eigen::MatrixXd& dr_dp, int link,
                    const Eigen::Vector3d& p_world) {
      for (int k = 0; k < rows; ++k) residuals[row + k] = r[k];
      if (!jacobians) return;
      const Eigen::Vector3d p_base = base.linear().transpose() * (p_world - t);
      if (jacobians[0]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> J(jacobians[0] + 3 * row, rows, 3);
        J = dr_dp * t_slope.asDiagonal();
      }
      if (jacobians[1]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>> J(jacobians[1] + 4 * row, rows, 4);
        J = dr_dp * RotatedPointJacobian(quat, p_base);
      }
      if (jacobians[2]) {
        JointJacobian(hand_, T, link, p_world, J_joints);
        J_joints = J_joints * slope.asDiagonal();
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[2] + hand_.NumDof() * row, rows, hand_.NumDof());
        J = dr_dp * J_joints;
      }
    };

    for (int i = 0; i < kNumKeypoints; ++i) {
      const Eigen::Vector3d p = T[links_[i]] * keypoints_.keypoints[i].p_link;
      const double w = problem_.weights[i];
      const Eigen::Vector3d r = w * (p - problem_.targets.row(i).transpose());
      emit(3 * i, 3, r.data(), w * Eigen::Matrix3d::Identity(), links_[i], p);
    }
    for (size_t j = 0; j < penalty_.size(); ++j) {
      const Eigen::Vector3d p = T[penalty_[j].link] * penalty_[j].p_link;
      Eigen::Vector3d gradient;
      const double d = problem_.object_surface->Signed(p, &gradient);
      const int row = 3 * kNumKeypoints + static_cast<int>(j);
      if (d >= 0) {  // outside: zero residual, zero Jacobian row (most points, most of the time)
        residuals[row] = 0;
        if (jacobians) {
          if (jacobians[0]) std::fill_n(jacobians[0] + 3 * row, 3, 0.0);
          if (jacobians[1]) std::fill_n(jacobians[1] + 4 * row, 4, 0.0);
          if (jacobians[2]) std::fill_n(jacobians[2] + hand_.NumDof() * row, hand_.NumDof(), 0.0);
        }
        continue;
      }
      const double r = -penalty_weight_ * d;
      emit(row, 1, &r, Eigen::MatrixXd(-penalty_weight_ * gradient.transpose()), penalty_[j].link, p);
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
  const BoundedMap& translation_map_;
  const BoundedMap& joint_map_;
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

IkSolver::IkSolver(const HandModel& hand, const KeypointSet& keypoints, IkOptions options)
    : hand_(hand), keypoints_(keypoints), options_(options) {
  ValidateKeypoints(keypoints_, hand_, "IK keypoints");
  if (!keypoints_.palm_center) {
    throw Error("IK keypoints for '" + hand.name() + "' have no palm_center (the start needs one)");
  }
  if (options_.restarts < 1) throw Error("IK needs at least one start");
  for (const auto& kp : keypoints_.keypoints) keypoint_links_.push_back(hand_.LinkIndex(kp.link));
  const auto T = LinkTransforms(hand_, RestPose(hand_));
  palm_centre_rest_ = T[hand_.LinkIndex(keypoints_.palm_center->link)] * keypoints_.palm_center->p_link;
  keypoint_mean_rest_ = KeypointPositions(hand_, keypoints_, T).colwise().mean().transpose();
  // Sampled always: the penalty uses them when switched on, the diagnostics whenever there is
  // an object surface.
  penalty_points_ = SampleHandCloud(hand_, RestPose(hand_), options_.penetration_points, kHandCloudSeed + 1);
}

IkSolver::~IkSolver() = default;

Eigen::VectorXd IkSolver::InitialPose(const IkProblem& problem, double roll) const {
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

IkResult IkSolver::Solve(const IkProblem& problem) const {
  const auto start_time = std::chrono::steady_clock::now();
  if (!problem.targets.allFinite()) throw Error("IK targets have non-finite values");
  if (problem.weights.size() != kNumKeypoints) {
    throw Error("IK needs " + std::to_string(kNumKeypoints) + " weights, got " + std::to_string(problem.weights.size()));
  }
  for (double w : problem.weights) {
    if (!std::isfinite(w) || w < 0) throw Error("IK weights must be finite and non-negative");
  }
  std::vector<PenaltyPoint> surface_points;
  for (int i = 0; i < penalty_points_.Size(); ++i) {
    surface_points.push_back({penalty_points_.link[i], penalty_points_.p_link.row(i).transpose()});
  }
  const std::vector<PenaltyPoint> no_points;
  const bool penalise = options_.penetration && problem.object_surface;
  const Eigen::VectorXd lower = hand_.LowerLimits(), upper = hand_.UpperLimits();
  const BoundedMap joint_map(lower, upper);
  const BoundedMap translation_map(Eigen::Vector3d::Constant(-options_.translation_bound),
                                   Eigen::Vector3d::Constant(options_.translation_bound));
  IkCost cost(hand_, keypoint_links_, keypoints_, problem, penalise ? surface_points : no_points,
              options_.penetration_weight, translation_map, joint_map);
  ceres::EigenQuaternionManifold quaternion_manifold;

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options_.max_iterations;
  // Damp every direction, not only those with large Jacobian columns: 18 residuals against up
  // to 30 variables leave directions (a distal joint near its limit) whose columns are tiny, and
  // Marquardt's diag(J'J) damping alone lets steps there run away. Measured on the shadowhand
  // round trip: 40% solved with Ceres's default 1e-6, 100% with 1e-2.
  solver_options.min_lm_diagonal = options_.min_damping;
  solver_options.jacobi_scaling = false;
  solver_options.function_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;

  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int s = 0; s < options_.restarts; ++s) {
    const Eigen::VectorXd q0 = InitialPose(problem, 2 * M_PI * s / options_.restarts);
    Eigen::Vector3d v = translation_map.Frees(q0.segment<3>(kPoseTranslation));
    const Eigen::Quaterniond q_rot(BaseTransform(q0).linear());
    double quat[4] = {q_rot.x(), q_rot.y(), q_rot.z(), q_rot.w()};
    Eigen::VectorXd u = joint_map.Frees(q0.tail(hand_.NumDof()));

    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem ceres_problem(problem_options);
    ceres_problem.AddResidualBlock(&cost, nullptr, v.data(), quat, u.data());
    ceres_problem.SetManifold(quat, &quaternion_manifold);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &ceres_problem, &summary);
    best.iterations += static_cast<int>(summary.iterations.size());
    best.starts = s + 1;

    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = translation_map.Values(v);
    base.linear() = Eigen::Quaterniond(quat[3], quat[0], quat[1], quat[2]).normalized().toRotationMatrix();
    const Eigen::VectorXd q = MakePose(hand_, base, joint_map.Values(u).cwiseMax(lower).cwiseMin(upper));
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best.q = q;
      best.best_start = s;
      best.termination = ceres::TerminationTypeToString(summary.termination_type);
      const auto T = LinkTransforms(hand_, q);
      const Eigen::VectorXd errors = (KeypointPositions(hand_, keypoints_, T) - problem.targets).rowwise().norm();
      best.rms_error = std::sqrt(errors.squaredNorm() / kNumKeypoints);
      best.max_error = errors.maxCoeff();
      best.max_penetration = 0;
      if (problem.object_surface) {
        for (const PenaltyPoint& p : surface_points) {
          best.max_penetration = std::max(best.max_penetration, -problem.object_surface->Signed(T[p.link] * p.p_link));
        }
      }
    }
    if (best.max_error < options_.stop_error && (!penalise || best.max_penetration < 1e-3)) break;
  }
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return best;
}

}  // namespace geomatch
