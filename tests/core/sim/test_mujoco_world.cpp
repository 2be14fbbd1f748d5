// The MuJoCo engine on the canonical cases the ODE engine is checked on (tests/core/sim/
// test_shake.cpp): a squeezed box holds, open jaws lose it, the mimic hands keep their linkages,
// the data-set hands alone keep their pose, and a run depends only on its inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "tests/test_util.h"
#include "tests/core/sim/sim_test_cases.h"

namespace geomatch {
namespace {

SimOptions Mujoco(Protocol p = Protocol::kGenDexGrasp) { return ProtocolOptions(p, Engine::kMujoco); }

using sim_test::Gripper2AndBox;
using sim_test::WorstCouplingError;

TEST(MujocoWorld, ASqueezedBoxHoldsUnderBothProtocolsAndOpenJawsLoseIt) {
  Gripper2AndBox s;
  for (const Protocol p : {Protocol::kGenDexGrasp, Protocol::kGravity}) {
    const ShakeResult held = RunShakeTest(s.sim, s.box, s.Pose(0.0148), Mujoco(p), true);
    EXPECT_TRUE(held.success) << ProtocolName(p) << ": " << held.failure;
    EXPECT_EQ(held.engine, "mujoco");
    EXPECT_EQ(held.engine_revision, kMujocoEngineRevision);
    EXPECT_GT(held.contacts_after_settle, 0);
    EXPECT_NEAR(held.frames.back().time, ProtocolDuration(Mujoco(p)), 1e-9);
    // Each jaw pushes the box towards the other: forces on the box point away from the jaw.
    const ShakeFrame& mid = FrameAt(held, 2.0);
    ASSERT_FALSE(mid.contacts.empty());
    for (const FrameContact& c : mid.contacts) {
      EXPECT_LT(c.force.dot(c.normal), 0) << "the hand pushes, it does not pull";
      EXPECT_NEAR(c.normal.norm(), 1, 1e-6);
    }
    const ShakeResult open = RunShakeTest(s.sim, s.box, s.Pose(0.0), Mujoco(p));
    EXPECT_FALSE(open.success) << ProtocolName(p);
    EXPECT_FALSE(open.blew_up);
    EXPECT_EQ(open.cause, p == Protocol::kGravity ? FailureCause::kTrialLost : FailureCause::kPushLost);
  }
}

TEST(MujocoWorld, AHandThatMissesTheObjectFails) {
  Gripper2AndBox s;
  const ShakeResult r = RunShakeTest(s.sim, s.box, s.Pose(0.0148, -0.3), Mujoco());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.contacts_after_settle, 0);
  EXPECT_GT(*std::max_element(r.displacement.begin(), r.displacement.end()), 0.02);
}

TEST(MujocoWorld, TheSameGraspGivesTheSameResult) {
  Gripper2AndBox s;
  const ShakeResult a = RunShakeTest(s.sim, s.box, s.Pose(0.012), Mujoco());
  const ShakeResult b = RunShakeTest(s.sim, s.box, s.Pose(0.012), Mujoco());
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.displacement, b.displacement);
}

TEST(MujocoWorld, MimicHandsHoldABoxWithTheirLinkagesIntact) {
  const SimObject box = MakeSimObject("box", LoadMesh(ResolveObject("box", std::nullopt)));
  for (const auto& [name, jaw, tolerance] : {std::tuple{"fourbar_gripper", 0.49, 1e-3}, std::tuple{"mimic_slider", 0.0225, 1e-4}}) {
    const HandModel hand = LoadHand(name, std::nullopt);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, -0.09);
    const Eigen::VectorXd q = MakePose(hand, base, Eigen::VectorXd::Constant(1, jaw));
    for (const Protocol p : {Protocol::kGenDexGrasp, Protocol::kGravity}) {
      const ShakeResult r = RunShakeTest(PrepareSimHand(hand), box, q, Mujoco(p), true);
      EXPECT_TRUE(r.success) << name << " " << ProtocolName(p) << ": " << r.failure;
      const double worst = WorstCouplingError(hand, r);
      EXPECT_LT(worst, tolerance) << name << " " << ProtocolName(p);
    }
  }
}

TEST(MujocoWorld, TheBundledHandsAndTheDataHandsAloneHoldTheirPose) {
  const DataRoot root = testing::TestDataRoot();
  const SimObject box = MakeSimObject("box", LoadMesh(ResolveObject("box", std::nullopt)));
  std::vector<std::string> names = {"gripper2", "gripper3", "fourbar_gripper", "mimic_slider"};
  if (root) {
    for (const auto& info : testing::kDataHands) names.push_back(info.name);
  }
  for (const std::string& name : names) {
    const HandModel hand = LoadHand(name, root);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0.5, 0, 0);
    const Eigen::VectorXd q = MakePose(hand, base, hand.RestJoints());
    for (const Protocol p : {Protocol::kGenDexGrasp, Protocol::kGravity}) {
      const ShakeResult r = RunShakeTest(PrepareSimHand(hand), box, q, Mujoco(p), true);
      EXPECT_FALSE(r.blew_up) << name;
      EXPECT_EQ(r.contacts_after_settle, 0) << name;
      const auto T = LinkTransforms(hand, q);
      double drift = 0;
      for (size_t l = 0; l < T.size(); ++l) {
        drift = std::max(drift, (r.frames.back().links[l].translation() - T[l].translation()).norm());
      }
      EXPECT_LT(drift, 0.002) << name << " " << ProtocolName(p);
    }
  }
}

TEST(MujocoWorld, OptionsThatCannotBeSimulatedAreRefused) {
  Gripper2AndBox s;
  SimOptions o = Mujoco();
  o.mujoco.timestep = 0.007;  // does not divide the 1/60 s protocol step
  EXPECT_THROW(RunShakeTest(s.sim, s.box, s.Pose(0.01), o), Error);
  EXPECT_THROW(SetOption(o, "mujoco.nonsense", "1"), Error);
  EXPECT_THROW(SetOption(o, "friction", "x"), Error);
  SetOption(o, "mujoco.impratio", "10");
  EXPECT_EQ(o.mujoco.impratio, 10);
  EXPECT_EQ(ParseEngine("mujoco"), Engine::kMujoco);
  EXPECT_THROW(ParseEngine("bullet"), Error);
}

}  // namespace
}  // namespace geomatch
