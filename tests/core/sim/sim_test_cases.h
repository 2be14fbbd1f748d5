#pragma once
// What both engines' shake tests share: the canonical case (the bundled parallel-jaw gripper2
// around the bundled 5 x 5 x 8 cm box, centred at the origin) and the coupling check of a
// recording.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_model.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "core/sim/sim_assets.h"

namespace geomatch::sim_test {

struct Gripper2AndBox {
  HandModel hand = LoadHand("gripper2", std::nullopt);
  SimHand sim = PrepareSimHand(hand);
  SimObject box = MakeSimObject("box", LoadMesh(ResolveObject("box", std::nullopt)));

  // Jaws along x around the box's 5 cm width; palm 1 cm below the box, approach +z.
  // Opening q: each jaw's inner face is at |x| = 0.04 - q, the box's faces at |x| = 0.025.
  Eigen::VectorXd Pose(double jaw, double z = -0.06) const {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, z);
    return MakePose(hand, base, Eigen::Vector2d(jaw, jaw));
  }
};

// A joint's value as a recorded frame shows it: the child link's motion relative to its parent.
inline double RecordedJointValue(const Joint& joint, const ShakeFrame& frame) {
  const Eigen::Isometry3d motion =
      joint.T_parent_joint.inverse() * frame.links[joint.parent_link].inverse() * frame.links[joint.child_link];
  if (joint.type == JointType::kPrismatic) return joint.axis.dot(motion.translation());
  const Eigen::Matrix3d& R = motion.linear();
  const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * joint.axis.dot(vee), 0.5 * (R.trace() - 1));
}

// The largest distance of a coupled joint from multiplier x actuated + offset over a one-DOF
// hand's recording (rad or m).
inline double WorstCouplingError(const HandModel& hand, const ShakeResult& r) {
  double worst = 0;
  for (const ShakeFrame& frame : r.frames) {
    const double actuated = RecordedJointValue(hand.joints()[hand.DofJoint(0)], frame);
    for (const Joint& joint : hand.joints()) {
      if (!joint.Coupled()) continue;
      const double want = joint.coupling.multiplier * actuated + joint.coupling.offset;
      worst = std::max(worst, std::abs(RecordedJointValue(joint, frame) - want));
    }
  }
  return worst;
}

}  // namespace geomatch::sim_test
