#include "core/hand/kinematics.h"

#include <cstdio>

#include "core/common/error.h"
#include "core/common/sanity.h"
#include "core/hand/rotation6d.h"

namespace geomatch {

int PoseSize(const HandModel& hand) { return kPoseJoints + hand.NumDof(); }

Eigen::VectorXd MakePose(const HandModel& hand, const Eigen::Isometry3d& T_world_base,
                         const Eigen::VectorXd& joints) {
  if (joints.size() != hand.NumDof()) {
    throw Error("hand '" + hand.name() + "': expected " + std::to_string(hand.NumDof()) +
                " joint angles, got " + std::to_string(joints.size()));
  }
  Eigen::VectorXd q(PoseSize(hand));
  q.segment<3>(kPoseTranslation) = T_world_base.translation();
  q.segment<6>(kPoseRotation) = RotationTo6d(T_world_base.linear());
  q.tail(hand.NumDof()) = joints;
  return q;
}

Eigen::VectorXd RestPose(const HandModel& hand) {
  return MakePose(hand, Eigen::Isometry3d::Identity(), hand.RestJoints());
}

Eigen::Isometry3d BaseTransform(const Eigen::VectorXd& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = q.segment<3>(kPoseTranslation);
  T.linear() = RotationFrom6d(q.segment<6>(kPoseRotation));
  return T;
}

namespace {

// The hand's pose size and finite values (what FK itself needs).
std::string Shortest(double x) {  // 0, 1e+300, 0.25: as a person writes it
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

void CheckPoseValues(const HandModel& hand, const Eigen::VectorXd& q) {
  if (q.size() != PoseSize(hand)) {
    throw Error("hand '" + hand.name() + "': pose has " + std::to_string(q.size()) +
                " values, expected " + std::to_string(PoseSize(hand)) + " (3 + 6 + " +
                std::to_string(hand.NumDof()) + " joints)");
  }
  if (!q.allFinite()) throw Error("hand '" + hand.name() + "': pose has non-finite values");
}

}  // namespace

void CheckPose(const HandModel& hand, const Eigen::VectorXd& q) {
  CheckPoseValues(hand, q);
  if (q.head<3>().cwiseAbs().maxCoeff() > kMaxPoseTranslation) {
    throw Error("hand '" + hand.name() + "': pose translation is over " + std::to_string(int(kMaxPoseTranslation)) +
                " m from the origin");
  }
  const Eigen::Vector3d a = q.segment<3>(kPoseRotation), b = q.segment<3>(kPoseRotation + 3);
  for (const Eigen::Vector3d* c : {&a, &b}) {
    if (!(c->norm() >= 1e-6 && c->norm() <= 1e6)) {
      throw Error("hand '" + hand.name() + "': pose rotation (q[3..8]) has a column of length " + Shortest(c->norm()) +
                  " (want 1e-6..1e6)");
    }
  }
  if (a.normalized().cross(b.normalized()).norm() < 1e-6) {
    throw Error("hand '" + hand.name() + "': pose rotation (q[3..8]) has parallel columns");
  }
  for (int k = 0; k < hand.NumDof(); ++k) {
    if (std::abs(q[kPoseJoints + k]) > kMaxJointValue) {
      throw Error("hand '" + hand.name() + "': joint value q[" + std::to_string(kPoseJoints + k) + "] = " +
                  Shortest(q[kPoseJoints + k]) + " is beyond any joint's reach (|q| <= " +
                  std::to_string(int(kMaxJointValue)) + ")");
    }
  }
}

double JointValue(const Joint& joint, const Eigen::VectorXd& q) {
  if (joint.dof >= 0) return q[kPoseJoints + joint.dof];
  if (joint.Coupled()) return joint.coupling.multiplier * q[kPoseJoints + joint.coupling.dof] + joint.coupling.offset;
  return 0;
}

std::vector<Eigen::Isometry3d> LinkTransforms(const HandModel& hand, const Eigen::VectorXd& q) {
  CheckPoseValues(hand, q);
  const auto& links = hand.links();
  std::vector<Eigen::Isometry3d> T(links.size());
  T[0] = BaseTransform(q);
  for (size_t i = 1; i < links.size(); ++i) {
    const Joint& joint = hand.joints()[links[i].parent_joint];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (joint.Moves()) {
      const double value = JointValue(joint, q);
      if (joint.type == JointType::kPrismatic) {
        motion.translation() = value * joint.axis;
      } else {
        motion.linear() = Eigen::AngleAxisd(value, joint.axis).toRotationMatrix();
      }
    }
    T[i] = T[joint.parent_link] * joint.T_parent_joint * motion;
  }
  return T;
}

Eigen::Matrix<double, 3, Eigen::Dynamic> PointJacobian(
    const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links,
    const Eigen::VectorXd& q, int link, const Eigen::Vector3d& p_link) {
  Eigen::Matrix<double, 3, Eigen::Dynamic> J =
      Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, PoseSize(hand));
  const Eigen::Vector3d p_world = T_world_links[link] * p_link;
  J.block<3, 3>(0, kPoseTranslation).setIdentity();
  // p_world = t + R p_base  =>  dp/dr6 = sum_k p_base[k] * d R.col(k) / d r6.
  const Eigen::Vector3d p_base = T_world_links[0].inverse() * p_world;
  const Eigen::Matrix<double, 9, 6> dR = RotationFrom6dJacobian(q.segment<6>(kPoseRotation));
  for (int k = 0; k < 3; ++k) J.block<3, 6>(0, kPoseRotation) += p_base[k] * dR.block<3, 6>(3 * k, 0);
  JointJacobian(hand, T_world_links, link, p_world, J.rightCols(hand.NumDof()));
  return J;
}

void JointJacobian(const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links, int link,
                   const Eigen::Vector3d& p_world, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_joints) {
  J_joints.setZero();
  for (int l = link; l > 0;) {
    const Joint& joint = hand.joints()[hand.links()[l].parent_joint];
    // A coupled joint adds its motion to its actuated joint's column, times the multiplier.
    const int column = joint.Coupled() ? joint.coupling.dof : joint.dof;
    if (column >= 0) {
      const double factor = joint.Coupled() ? joint.coupling.multiplier : 1.0;
      const Eigen::Vector3d axis_world = T_world_links[l].linear() * joint.axis;
      if (joint.type == JointType::kPrismatic) {
        J_joints.col(column) += factor * axis_world;
      } else {
        J_joints.col(column) += factor * axis_world.cross(p_world - T_world_links[l].translation());
      }
    }
    l = joint.parent_link;
  }
}

}  // namespace geomatch
