// The batch runner: perturbed trials within their bounds and seeded by the grasp alone, a success
// probability that tells a squeeze from an open gripper, outcomes that do not depend on the
// worker count, repeated poses tested once, and the quality measures at the settled contacts.
#include <gtest/gtest.h>

#include <cmath>

#include "core/data/catalog.h"
#include "core/eval/grasp_eval.h"
#include "core/eval/shake_batch.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/hand/rotation6d.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

struct Gripper2AndBox {
  GraspAssets assets;
  Gripper2AndBox() {
    GraspEntry g = Grasp(0.0148);
    LoadGraspAssets(g, 0, "test", false, std::nullopt, Engine::kOde, &assets);
  }
  // Jaws along x around the bundled box's 5 cm width, palm 1 cm below it (tests/core/sim).
  GraspEntry Grasp(double jaw) const {
    static const HandModel hand = LoadHand("gripper2", std::nullopt);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, -0.06);
    GraspEntry g;
    g.hand = "gripper2";
    g.object = "box";
    g.q = MakePose(hand, base, Eigen::Vector2d(jaw, jaw));
    return g;
  }
};

TEST(ShakeBatch, PerturbedPosesStayWithinTheirBoundsAndDependOnTheGraspAlone) {
  const Gripper2AndBox s;
  const GraspEntry g = s.Grasp(0.0148);
  const TrialSettings t = DefaultTrials(64, 3);
  const Eigen::Matrix3d R = RotationFrom6d(g.q.segment<6>(kPoseRotation));
  int inner = 0;
  for (int k = 0; k < 64; ++k) {
    const Eigen::VectorXd p = PerturbedPose(g.q, t, PoseKey(g), k);
    const double shift = (p.head<3>() - g.q.head<3>()).norm();
    EXPECT_LE(shift, 0.005 + 1e-12);
    inner += shift < 0.0025;
    const double turn = Eigen::AngleAxisd(RotationFrom6d(p.segment<6>(kPoseRotation)) * R.transpose()).angle();
    EXPECT_LE(turn, 5 * M_PI / 180 + 1e-9);
    EXPECT_TRUE(p.tail(2).isApprox(g.q.tail(2), 0)) << "joints stay";
    EXPECT_TRUE(p.isApprox(PerturbedPose(g.q, t, PoseKey(g), k), 0)) << "seeded";
  }
  // Uniform in the ball: an eighth of the draws within half the radius (64 draws: 8 expected).
  EXPECT_GE(inner, 2);
  EXPECT_LE(inner, 18);
  EXPECT_FALSE(PerturbedPose(g.q, t, PoseKey(g), 0).isApprox(PerturbedPose(g.q, DefaultTrials(64, 4), PoseKey(g), 0)));
}

TEST(ShakeBatch, TheSuccessProbabilityTellsASqueezeFromAnOpenGripper) {
  const Gripper2AndBox s;
  BatchOptions options;
  options.trials = DefaultTrials(6, 0);
  const SimHand& hand = s.assets.sim.at("gripper2");
  const SimObject& box = s.assets.objects.at("box");
  const GraspOutcome held = TestGrasp(hand, box, s.Grasp(0.0148), 0, options);
  const GraspOutcome open = TestGrasp(hand, box, s.Grasp(0.0), 1, options);
  EXPECT_TRUE(held.success);
  EXPECT_EQ(held.trials_count, 6);
  EXPECT_GE(held.trials_held, 4);
  EXPECT_FALSE(open.success);
  EXPECT_EQ(open.trials_held, 0);
  EXPECT_EQ(open.cause, "push");
  EXPECT_GE(open.lost_at, 0);
  // The verdict is the unperturbed run's.
  EXPECT_EQ(held.displacement, RunShakeTest(hand, box, s.Grasp(0.0148).q, options.sim).displacement);
  // Quality at the settled contacts. ODE's squeeze settles on one point per jaw: two point
  // contacts cannot resist a turn about the line between them, so epsilon is 0 (a flat wrench
  // space). MuJoCo's jaws touch the faces in patches (several points each): epsilon > 0. The open
  // jaws touch nothing.
  ASSERT_TRUE(held.epsilon && open.epsilon);
  EXPECT_EQ(held.quality_contacts, 2);
  EXPECT_EQ(*held.epsilon, 0);
  EXPECT_EQ(*open.epsilon, 0);
  EXPECT_EQ(open.quality_contacts, 0);
  BatchOptions mujoco;
  mujoco.sim = ProtocolOptions(Protocol::kGenDexGrasp, Engine::kMujoco);
  const GraspOutcome patches = TestGrasp(hand, box, s.Grasp(0.0148), 0, mujoco);
  EXPECT_TRUE(patches.success) << patches.failure;
  EXPECT_GT(patches.quality_contacts, 2);
  EXPECT_GT(*patches.epsilon, 0);
}

TEST(ShakeBatch, OutcomesDoNotDependOnTheWorkersAndRepeatsAreTestedOnce) {
  const Gripper2AndBox s;
  const std::vector<GraspEntry> grasps = {s.Grasp(0.0148), s.Grasp(0.0), s.Grasp(0.0148), s.Grasp(0.012)};
  BatchOptions one;
  one.jobs = 1;
  int distinct = 0;
  one.started = [&](int n) { distinct = n; };
  BatchOptions two = one;
  two.jobs = 2;
  const auto a = RunShakeBatch(s.assets, grasps, {0, 1, 2, 3}, one);
  const auto b = RunShakeBatch(s.assets, grasps, {0, 1, 2, 3}, two);
  EXPECT_EQ(distinct, 3);
  ASSERT_EQ(a.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, static_cast<int>(i));
    EXPECT_EQ(a[i].success, b[i].success);
    EXPECT_EQ(a[i].displacement, b[i].displacement);
  }
  EXPECT_EQ(a[2].displacement, a[0].displacement);
  EXPECT_EQ(a[2].seconds, 0);  // the copy ran no physics
}

TEST(ShakeBatch, ABootstrapIntervalBracketsTheMean) {
  const MeanInterval same = BootstrapMean({0.5, 0.5, 0.5});
  EXPECT_DOUBLE_EQ(same.low, 0.5);
  EXPECT_DOUBLE_EQ(same.high, 0.5);
  std::vector<double> coin(100, 0.0);
  for (int i = 0; i < 50; ++i) coin[i] = 1;
  const MeanInterval c = BootstrapMean(coin);
  EXPECT_DOUBLE_EQ(c.mean, 0.5);
  // The normal approximation's half-width is 1.96 * 0.05 = 0.098.
  EXPECT_NEAR(c.high - c.low, 0.196, 0.04);
  EXPECT_LT(c.low, 0.5);
  EXPECT_GT(c.high, 0.5);
  EXPECT_EQ(BootstrapMean(coin, 1000, 7).low, BootstrapMean(coin, 1000, 7).low);
}

}  // namespace
}  // namespace geomatch
