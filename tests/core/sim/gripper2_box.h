#pragma once
// The canonical shake-test case both engines' tests use: the bundled parallel-jaw gripper2
// around the bundled 5 x 5 x 8 cm box, centred at the origin.
#include <Eigen/Geometry>
#include <optional>

#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_model.h"
#include "core/hand/kinematics.h"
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

}  // namespace geomatch::sim_test
