#pragma once
// The free variables of a least-squares problem over a hand pose, shared by IK (core/ik) and
// grasp synthesis (core/synth). Ceres sees three parameter blocks:
//   v[3]    free root translation, t = mid + half sin(v) (each component within a bound)
//   quat[4] root rotation, unit quaternion (x, y, z, w), on Ceres's quaternion manifold
//   u[dof]  free joint angles, angle = mid + half sin(u) (within the URDF limits)
// so no solver step can leave the bounds. PoseAtParameters evaluates the pose at given blocks
// and writes residual rows and their Jacobians for points fixed in links.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/hand/kinematics.h"

namespace geomatch::pose_variables {

// d(R p)/d(x, y, z, w) for a unit quaternion (Eigen's coefficient order), 3 x 4.
inline Eigen::Matrix<double, 3, 4> RotatedPointJacobian(const Eigen::Quaterniond& q, const Eigen::Vector3d& p) {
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
// their URDF limits, the root translation within a bound. Every step then stays in bounds
// without Ceres's projected line search, which stalls when a redundant joint (a finger's
// abduction, say) reaches its limit first (measured: shadowhand IK round trip 53% with Ceres box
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

// The maps of one hand: translation within +-translation_bound, joints within their limits.
struct PoseMaps {
  PoseMaps(const HandModel& hand, double translation_bound)
      : translation(Eigen::Vector3d::Constant(-translation_bound), Eigen::Vector3d::Constant(translation_bound)),
        joints(hand.LowerLimits(), hand.UpperLimits()) {}
  BoundedMap translation, joints;

  // Parameter blocks for pose q (MultiDex layout).
  void ToParameters(const HandModel& hand, const Eigen::VectorXd& q, Eigen::Vector3d* v, double quat[4],
                    Eigen::VectorXd* u) const {
    *v = translation.Frees(q.segment<3>(kPoseTranslation));
    const Eigen::Quaterniond r(BaseTransform(q).linear());
    quat[0] = r.x();
    quat[1] = r.y();
    quat[2] = r.z();
    quat[3] = r.w();
    *u = joints.Frees(q.tail(hand.NumDof()));
  }
  // Pose q (MultiDex layout) at the parameter blocks; joints clamped to the limits exactly.
  Eigen::VectorXd FromParameters(const HandModel& hand, const Eigen::Vector3d& v, const double quat[4],
                                 const Eigen::VectorXd& u) const {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = translation.Values(v);
    base.linear() = Eigen::Quaterniond(quat[3], quat[0], quat[1], quat[2]).normalized().toRotationMatrix();
    return MakePose(hand, base, joints.Values(u).cwiseMax(hand.LowerLimits()).cwiseMin(hand.UpperLimits()));
  }
};

// The pose at Ceres's parameter blocks (v, quat, u) and the Jacobian rows of residuals that
// depend on points fixed in links.
class PoseAtParameters {
 public:
  PoseAtParameters(const HandModel& hand, const PoseMaps& maps, double const* const* params)
      : hand_(hand), quat_(params[1][3], params[1][0], params[1][1], params[1][2]) {
    const Eigen::Map<const Eigen::Vector3d> v(params[0]);
    const Eigen::Map<const Eigen::VectorXd> u(params[2], hand.NumDof());
    t_slope_ = maps.translation.Slopes(v);
    joint_slope_ = maps.joints.Slopes(u);
    base_.setIdentity();
    base_.translation() = maps.translation.Values(v);
    base_.linear() = quat_.normalized().toRotationMatrix();
    T_ = LinkTransforms(hand, MakePose(hand, base_, maps.joints.Values(u)));
    J_joints_.resize(3, hand.NumDof());
  }
  const std::vector<Eigen::Isometry3d>& T() const { return T_; }

  // Rows [row, row + rows): values r; zero Jacobian rows (to be filled by AddRows).
  void SetRows(int row, int rows, const double* r, double* residuals, double** jacobians) const {
    for (int k = 0; k < rows; ++k) residuals[row + k] = r[k];
    if (!jacobians) return;
    if (jacobians[0]) std::fill_n(jacobians[0] + 3 * row, 3 * rows, 0.0);
    if (jacobians[1]) std::fill_n(jacobians[1] + 4 * row, 4 * rows, 0.0);
    if (jacobians[2]) std::fill_n(jacobians[2] + hand_.NumDof() * row, hand_.NumDof() * rows, 0.0);
  }
  // Adds d r / d p_world (rows x 3) times d p_world / d params to rows [row, row + rows), for the
  // point p_world fixed in link `link`.
  void AddRows(int row, int rows, const Eigen::MatrixXd& dr_dp, int link, const Eigen::Vector3d& p_world,
               double** jacobians) {
    if (!jacobians) return;
    const Eigen::Vector3d p_base = base_.linear().transpose() * (p_world - base_.translation());
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> J(jacobians[0] + 3 * row, rows, 3);
      J += dr_dp * t_slope_.asDiagonal();
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>> J(jacobians[1] + 4 * row, rows, 4);
      J += dr_dp * RotatedPointJacobian(quat_, p_base);
    }
    if (jacobians[2]) {
      JointJacobian(hand_, T_, link, p_world, J_joints_);
      J_joints_ = J_joints_ * joint_slope_.asDiagonal();
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
          jacobians[2] + hand_.NumDof() * row, rows, hand_.NumDof());
      J += dr_dp * J_joints_;
    }
  }
  // SetRows then AddRows: a residual block that depends on one point.
  void EmitRows(int row, int rows, const double* r, const Eigen::MatrixXd& dr_dp, int link,
                const Eigen::Vector3d& p_world, double* residuals, double** jacobians) {
    SetRows(row, rows, r, residuals, jacobians);
    AddRows(row, rows, dr_dp, link, p_world, jacobians);
  }

 private:
  const HandModel& hand_;
  Eigen::Quaterniond quat_;
  Eigen::Vector3d t_slope_;
  Eigen::VectorXd joint_slope_;
  Eigen::Isometry3d base_;
  std::vector<Eigen::Isometry3d> T_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_joints_;
};

}  // namespace geomatch::pose_variables
