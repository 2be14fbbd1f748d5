#pragma once
// Forward kinematics and point Jacobians of a hand pose q in MultiDex layout:
//   q = [ t (3, metres, world) | r6 (6, continuous rotation of the hand base) | joints (NumDof) ]
// so that T_world_base = [RotationFrom6d(r6) | t].
#include <Eigen/Geometry>
#include <vector>

#include "core/hand/hand_model.h"

namespace geomatch {

constexpr int kPoseTranslation = 0;
constexpr int kPoseRotation = 3;
constexpr int kPoseJoints = 9;

int PoseSize(const HandModel& hand);
// Builds q from a base placement and joint angles.
Eigen::VectorXd MakePose(const HandModel& hand, const Eigen::Isometry3d& T_world_base,
                         const Eigen::VectorXd& joints);
// Identity base placement, joints at the hand's rest angles.
Eigen::VectorXd RestPose(const HandModel& hand);
Eigen::Isometry3d BaseTransform(const Eigen::VectorXd& q);

// The value (rad or m) of any joint at pose q: its own entry for an actuated joint, the
// coupling applied to its actuated joint's entry for a coupled one, 0 for a fixed joint.
double JointValue(const Joint& joint, const Eigen::VectorXd& q);

// T_world_link for every link (HandModel::links() order). Throws geomatch::Error if q has the
// wrong size or non-finite entries.
std::vector<Eigen::Isometry3d> LinkTransforms(const HandModel& hand, const Eigen::VectorXd& q);
// What a pose must be before physics or rendering trusts it: the hand's size, finite, a
// translation within kMaxPoseTranslation of the origin, and two rotation columns of length
// 1e-6..1e6 that are not parallel, and joint values within kMaxJointValue. Throws geomatch::Error
// saying which.
inline constexpr double kMaxPoseTranslation = 100;  // m
void CheckPose(const HandModel& hand, const Eigen::VectorXd& q);

// d p_world / d q (3 x PoseSize) of the point `p_link` fixed in link `link`, given the link
// transforms at q. A coupled joint's motion counts towards its actuated joint (chain rule).
Eigen::Matrix<double, 3, Eigen::Dynamic> PointJacobian(
    const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links,
    const Eigen::VectorXd& q, int link, const Eigen::Vector3d& p_link);

// The joint columns only: writes d p_world / d joint_d into column d of `J_joints`
// (3 x NumDof, zeroed first) for the point p_world fixed in link `link`.
void JointJacobian(const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links, int link,
                   const Eigen::Vector3d& p_world, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J_joints);

}  // namespace geomatch
