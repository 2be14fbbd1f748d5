// The physics test on canonical cases whose outcome is known without a simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <tuple>

#include "core/common/error.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/primitives.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake.h"
#include "core/sim/sim_assets.h"
#include "tests/test_util.h"
#include "tests/core/sim/sim_test_cases.h"

namespace geomatch {
namespace {

using sim_test::Gripper2AndBox;
using sim_test::WorstCouplingError;

TEST(ShakeTest, ParallelJawSqueezingABoxHolds) {
  Gripper2AndBox s;
  const ShakeResult r = RunShakeTest(s.sim, s.box, s.Pose(0.0148));
  EXPECT_TRUE(r.success) << r.failure;
  EXPECT_FALSE(r.blew_up);
  EXPECT_GT(r.contacts_after_settle, 0);
  for (int k = 0; k < 6; ++k) EXPECT_LT(r.displacement[k], 0.02) << kPushNames[k];
  // Refinement closed both jaws (prismatic: the step is clamped at the limit).
  EXPECT_DOUBLE_EQ(r.refined_q[kPoseJoints], s.hand.UpperLimits()[0]);
  EXPECT_DOUBLE_EQ(r.refined_q[kPoseJoints + 1], s.hand.UpperLimits()[1]);
}

TEST(ShakeTest, ContactCapsBoundTheContactsAndKeepTheSqueezeHolding) {
  // The jaws' spheres press the box's two faces: ODE finds up to 4 contacts per sphere. Keeping
  // the deepest one per sphere, or a few per jaw spread over its patch, still holds the box.
  Gripper2AndBox s;
  const Eigen::VectorXd q = s.Pose(0.0148);
  const ShakeResult all = RunShakeTest(s.sim, s.box, q);
  SimOptions per_sphere = ProtocolOptions(Protocol::kGenDexGrasp);
  per_sphere.contacts_per_sphere = 1;
  const ShakeResult one = RunShakeTest(s.sim, s.box, q, per_sphere);
  SimOptions per_body = per_sphere;
  per_body.contacts_per_body = 3;
  const ShakeResult capped = RunShakeTest(s.sim, s.box, q, per_body);
  EXPECT_TRUE(all.success && one.success && capped.success) << all.failure << one.failure << capped.failure;
  EXPECT_LE(one.contacts_after_settle, static_cast<int>(s.sim.collision.spheres.size()));
  // Two jaw bodies touch the box (the palm stays clear of it), three contacts each at most.
  EXPECT_GE(capped.contacts_after_settle, 2);
  EXPECT_LE(capped.contacts_after_settle, 2 * 3);
  // One per body: one per jaw.
  per_body.contacts_per_body = 1;
  const ShakeResult single = RunShakeTest(s.sim, s.box, q, per_body);
  EXPECT_EQ(single.contacts_after_settle, 2);
}

TEST(ShakeTest, SoftnessMeantAtTheTestsOwnStepChangesNothingThere) {
  // ProtocolOptions says the ERP and CFM are meant at the protocol's own step, where they are
  // used as they are: the same run bit for bit as options that leave the step unsaid.
  Gripper2AndBox s;
  const Eigen::VectorXd q = s.Pose(0.0148);
  const SimOptions said = ProtocolOptions(Protocol::kGenDexGrasp);
  SimOptions unsaid = said;
  unsaid.softness_step = 0;
  EXPECT_DOUBLE_EQ(said.softness_step, said.step / said.substeps);
  const ShakeResult a = RunShakeTest(s.sim, s.box, q, unsaid);
  const ShakeResult b = RunShakeTest(s.sim, s.box, q, said);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(a.displacement[k], b.displacement[k]) << kPushNames[k];
  // At a finer step with the softness kept, the squeeze holds as it does at the test's step.
  const SimOptions finer = Finer(said, 4);
  const ShakeResult c = RunShakeTest(s.sim, s.box, q, finer);
  EXPECT_TRUE(c.success) << c.failure;
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(c.displacement[k], a.displacement[k], 0.005) << kPushNames[k];
}

TEST(ShakeTest, TheRefinementClosesAnAlmostTouchingGrasp) {
  // Jaws 4 mm short of the box: within the refinement's 5 mm, so it drives both jaws closed
  // (to their limit) and the grasp holds; switched off, the targets stay where the jaws are.
  Gripper2AndBox s;
  const Eigen::VectorXd q = s.Pose(0.011);
  const ShakeResult r = RunShakeTest(s.sim, s.box, q);
  EXPECT_TRUE(r.success) << r.failure;
  EXPECT_DOUBLE_EQ(r.refined_q[kPoseJoints], s.hand.UpperLimits()[0]);
  SimOptions no_refine = ProtocolOptions(Protocol::kGenDexGrasp);
  no_refine.refine = false;
  EXPECT_TRUE(RunShakeTest(s.sim, s.box, q, no_refine).refined_q.isApprox(q));
}

TEST(ShakeTest, OpenGripperNotTouchingFails) {
  Gripper2AndBox s;
  const ShakeResult r = RunShakeTest(s.sim, s.box, s.Pose(0.0));
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.blew_up);
  EXPECT_EQ(r.contacts_after_settle, 0);
  // Nothing within 5 mm: the refinement leaves the joints alone.
  EXPECT_TRUE(r.refined_q.isApprox(s.Pose(0.0)));
  EXPECT_GT(*std::max_element(r.displacement.begin(), r.displacement.end()), 0.02);
  EXPECT_NE(r.failure.find("moved"), std::string::npos) << r.failure;
}

TEST(ShakeTest, HandDeepInsideTheObjectIsNeverASuccess) {
  Gripper2AndBox s;
  const ShakeResult r = RunShakeTest(s.sim, s.box, s.Pose(0.02, -0.01));
  EXPECT_FALSE(r.success) << "a hand inside the box held it";
  EXPECT_GT(r.initial_penetration, 0.01);
}

TEST(ShakeTest, SameGraspSameResult) {
  Gripper2AndBox s;
  const Eigen::VectorXd q = s.Pose(0.012);
  const ShakeResult a = RunShakeTest(s.sim, s.box, q, ProtocolOptions(Protocol::kGenDexGrasp), true);
  const ShakeResult b = RunShakeTest(s.sim, s.box, q, ProtocolOptions(Protocol::kGenDexGrasp), true);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.displacement, b.displacement);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  EXPECT_EQ(a.frames.size(), 1u + 200u + 300u);
  EXPECT_TRUE(a.frames.back().object.isApprox(b.frames.back().object, 0.0));
}

// Issue 26: the mimic hands squeeze the box (jaws 0.45 mm inside each face) and hold it, and
// every coupled joint stays on multiplier x actuated + offset throughout the recording.
TEST(ShakeTest, MimicHandsHoldABoxWithTheirLinkagesIntact) {
  const SimObject box = MakeSimObject("box", LoadMesh(ResolveObject("box", std::nullopt)));
  // fourbar_gripper: gap 2 mm + 0.1 sin(angle); mimic_slider: gap 4 mm + 2 q.
  for (const auto& [name, jaw, tolerance] : {std::tuple{"fourbar_gripper", 0.49, 1e-3}, std::tuple{"mimic_slider", 0.0225, 1e-4}}) {
    const HandModel hand = LoadHand(name, std::nullopt);
    ASSERT_EQ(hand.NumDof(), 1);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, -0.09);
    const Eigen::VectorXd q = MakePose(hand, base, Eigen::VectorXd::Constant(1, jaw));
    const ShakeResult r = RunShakeTest(PrepareSimHand(hand), box, q, ProtocolOptions(Protocol::kGenDexGrasp), true);
    EXPECT_TRUE(r.success) << name << ": " << r.failure << " (refined target " << r.refined_q.tail(1)[0] << ")";
    const double worst = WorstCouplingError(hand, r);
    EXPECT_LT(worst, tolerance) << name;
  }
}

// Issue 25: the gravity protocol on the canonical cases: the squeezed box stays in the jaws
// under gravity along every axis; the open jaws lose it; the recording plays six trials.
TEST(ShakeTest, GravityProtocolHoldsTheSqueezedBoxAndLosesTheOpenOne) {
  Gripper2AndBox s;
  const SimOptions gravity = ProtocolOptions(Protocol::kGravity);
  const ShakeResult held = RunShakeTest(s.sim, s.box, s.Pose(0.0148), gravity, true);
  EXPECT_TRUE(held.success) << held.failure;
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(held.trial_contacts[k], 0) << kPushNames[k];
    EXPECT_LT(held.displacement[k], 0.02) << kPushNames[k];  // along x the saturated jaws drift together
  }
  EXPECT_NEAR(held.frames.back().time, ProtocolDuration(gravity), 1e-9);
  EXPECT_EQ(PhaseAt(gravity, 0.5), "gravity +x");
  EXPECT_EQ(PhaseAt(gravity, ProtocolDuration(gravity) - 0.01), "gravity -z");
  const ShakeResult open = RunShakeTest(s.sim, s.box, s.Pose(0.0), gravity);
  EXPECT_FALSE(open.success);
  EXPECT_NE(open.failure.find("lost the object under gravity"), std::string::npos) << open.failure;
  EXPECT_EQ(ParseProtocol("gravity"), Protocol::kGravity);
  EXPECT_THROW(ParseProtocol("isaac"), Error);
}

TEST(ShakeTest, DataHandsAloneHoldTheirPose) {
  // Each data-set hand far from a free object: nothing touches, nothing may blow up, and the
  // drives keep every link where the pose puts it.
  GEOMATCH_REQUIRE_DATA(root);
  const SimObject box = MakeSimObject("box", LoadMesh(ResolveObject("box", std::nullopt)));
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, root);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0.5, 0, 0);
    const Eigen::VectorXd q = MakePose(hand, base, hand.RestJoints());
    const ShakeResult r = RunShakeTest(PrepareSimHand(hand), box, q, ProtocolOptions(Protocol::kGenDexGrasp), true);
    EXPECT_FALSE(r.blew_up) << info.name;
    EXPECT_EQ(r.contacts_after_settle, 0) << info.name;
    const auto T = LinkTransforms(hand, q);
    double drift = 0;
    for (size_t l = 0; l < T.size(); ++l) {
      drift = std::max(drift, (r.frames.back().links[l].translation() - T[l].translation()).norm());
    }
    EXPECT_LT(drift, 0.002) << info.name;
  }
}

TEST(ShakeTest, AShadowhandGraspGetsTheSameVerdictWithAnEightTimesFinerStep) {
  // A GeoMatch prediction on the medium sphere (seed-7 model, 16 chains) that holds: the
  // fingers wrap it. With 0.1 kg links at the default step, QuickStep let the finger chains
  // yield and the sphere moved 4.2 cm in one push; with 1/1920 s steps it moves 0.5 cm.
  GEOMATCH_REQUIRE_DATA(root);
  const HandModel hand = LoadHand("shadowhand", root);
  const std::vector<double> values = {
      -0.2209836202229051,  -0.02812460714130759, -0.2669251023399013,  -0.7493105827072728, -0.017686377389099228,
      0.6619825093593771,   0.0912679153271337,   -0.9928619229747264,  0.07678130982711714, -0.07118221737593657,
      -0.7402551509007768,  -0.34410051523371166, 1.0932722727119426e-08, 1.2682305180837263, 1.5306036310812772,
      -0.40971922811697153, 0.023590866896817664, 1.4094837317499889,   1.5707963022350782,  0.09517628017321764,
      0.01713077978561084,  1.5707770620659434,   1.5707963178677835,   0.10019086993972592, -0.25508827363000625,
      1.570794327995904,    0.020306859085966744, 0.1465724220832052,   0.17762658607091644, 1.0429655076063347,
      0.04492585957783019,  -0.19030105418044732, 0.8949875715405067};
  const Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<int>(values.size()));
  const SimHand sim_hand = PrepareSimHand(hand);
  const SimObject sphere = MakeSimObject("contactdb+sphere_medium", LoadMesh(ResolveObject("contactdb+sphere_medium", root)));
  const SimOptions fine = Finer(ProtocolOptions(Protocol::kGenDexGrasp), 8);
  const ShakeResult coarse_result = RunShakeTest(sim_hand, sphere, q);
  const ShakeResult fine_result = RunShakeTest(sim_hand, sphere, q, fine);
  const auto worst = [](const ShakeResult& r) { return *std::max_element(r.displacement.begin(), r.displacement.end()); };
  EXPECT_TRUE(fine_result.success) << fine_result.failure;
  EXPECT_TRUE(coarse_result.success) << coarse_result.failure;
  EXPECT_LT(worst(coarse_result), 0.012);
  EXPECT_NEAR(worst(coarse_result), worst(fine_result), 0.006);
}

TEST(ShakeTest, TheRefinementClosesTheFingersButLeavesTheShadowhandsWrist) {
  // A ball 2 mm in front of the index fingertip: the contact's gradient reaches the wrist too,
  // but only finger joints may move (the reference test optimises those alone).
  GEOMATCH_REQUIRE_DATA(root);
  const HandModel hand = LoadHand("shadowhand", root);
  const HandCloud cloud = SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed);
  const Eigen::VectorXd q = MakePose(hand, Eigen::Isometry3d::Identity(), hand.RestJoints());
  const auto T = LinkTransforms(hand, q);
  const int tip = hand.LinkIndex("ffdistal");
  ASSERT_GE(tip, 0);
  int i = 0;
  while (i < cloud.Size() && cloud.link[i] != tip) ++i;
  ASSERT_LT(i, cloud.Size());
  const Eigen::Vector3d p = T[tip] * cloud.p_link.row(i).transpose();
  const Eigen::Vector3d n = T[tip].linear() * cloud.n_link.row(i).transpose();
  const double radius = 0.03;
  TriMesh ball = MakeSphere(radius);
  ball.vertices.rowwise() += (p + (radius + 0.002) * n).transpose();
  const SimObject object = MakeSimObject("ball", ball);
  const Eigen::VectorXd refined = RefineGrasp(hand, cloud, *object.distance, q, ProtocolOptions(Protocol::kGenDexGrasp));
  const std::vector<bool> wrist = hand.WristDofs();
  // The fingertip point's own gradient on the wrist joints is far from zero: without the rule
  // the step would turn the wrist.
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, hand.NumDof());
  JointJacobian(hand, T, tip, p, J);
  const Eigen::VectorXd g = J.transpose() * n;
  ASSERT_TRUE(wrist[0] && wrist[1]);
  EXPECT_GT(g.head(2).cwiseAbs().maxCoeff(), 0.01);
  int moved = 0;
  for (int d = 0; d < hand.NumDof(); ++d) {
    const double step = std::abs(refined[kPoseJoints + d] - q[kPoseJoints + d]);
    if (wrist[d]) {
      EXPECT_EQ(step, 0.0) << hand.joints()[hand.DofJoint(d)].name;
    } else {
      moved += step > 0.1;
    }
  }
  EXPECT_GE(moved, 1);
  EXPECT_TRUE(refined.head(kPoseJoints).isApprox(q.head(kPoseJoints)));
}

TEST(ShakeTest, RecordingIsIndexedByProtocolTime) {
  const SimOptions o = ProtocolOptions(Protocol::kGenDexGrasp);
  EXPECT_NEAR(ProtocolDuration(o), 500.0 / 60, 1e-12);
  EXPECT_EQ(PhaseAt(o, 0.0), "settle");
  EXPECT_EQ(PhaseAt(o, 3.32), "settle");
  EXPECT_EQ(PhaseAt(o, 200.0 / 60), "push +x");  // step 200 starts the first push
  EXPECT_EQ(PhaseAt(o, 250.0 / 60 + 0.001), "push -x");
  EXPECT_EQ(PhaseAt(o, 8.3), "push -z");
  EXPECT_EQ(PhaseAt(o, 9.0), "done");
  ShakeResult r;
  EXPECT_THROW(FrameAt(r, 0), Error);
  for (int i = 0; i < 3; ++i) {
    ShakeFrame f;
    f.time = i * 0.5;
    r.frames.push_back(f);
  }
  EXPECT_DOUBLE_EQ(FrameAt(r, -1).time, 0.0);
  EXPECT_DOUBLE_EQ(FrameAt(r, 0.2).time, 0.0);
  EXPECT_DOUBLE_EQ(FrameAt(r, 0.3).time, 0.5);
  EXPECT_DOUBLE_EQ(FrameAt(r, 7).time, 1.0);
}

TEST(ShakeTest, BadInputIsRejected) {
  Gripper2AndBox s;
  Eigen::VectorXd q = s.Pose(0.01);
  q[0] = std::nan("");
  EXPECT_THROW(RunShakeTest(s.sim, s.box, q), Error);
  EXPECT_THROW(RunShakeTest(s.sim, s.box, Eigen::VectorXd::Zero(4)), Error);
  TriMesh open;  // one triangle encloses nothing
  open.vertices = Vertices(3, 3);
  open.vertices << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  open.faces = Faces(1, 3);
  open.faces << 0, 1, 2;
  EXPECT_THROW(MakeSimObject("sheet", open), Error);
}

}  // namespace
}  // namespace geomatch
