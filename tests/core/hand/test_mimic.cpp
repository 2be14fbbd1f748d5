// Mimic joints (issue 26): coupled to their actuated joint in the model, FK and the checks, and
// refused with a one-line error when the URDF's coupling cannot work.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "core/hand/hand_checks.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoint_suggest.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

HandModel Builtin(const std::string& name, HandProfile::Mimic mode = HandProfile::Mimic::kDefault) {
  HandSource source = ResolveHand(name, std::nullopt);
  source.profile.mimic = mode;
  return HandModel::Load(source.urdf, source.name, source.profile, source.mesh_roots);
}

TEST(Mimic, FourBarGripperHasOneActuatedJointAndFiveCoupled) {
  const HandModel hand = Builtin("fourbar_gripper");
  EXPECT_EQ(hand.NumDof(), 1);
  EXPECT_EQ(hand.NumCoupled(), 5);
  EXPECT_EQ(PoseSize(hand), 10);
  EXPECT_EQ(hand.joints()[hand.DofJoint(0)].name, "finger_joint");
  for (const Joint& j : hand.joints()) {
    if (j.name == "right_inner_finger_joint") {
      // A mimic of a mimic (of finger_joint, -1 x 1): resolved to the actuated joint.
      EXPECT_EQ(j.coupling.dof, 0);
      EXPECT_DOUBLE_EQ(j.coupling.multiplier, -1);
    }
  }
}

// FK of the coupled hand equals FK of the same URDF with every joint free and the coupling
// applied by hand (value = multiplier x parent + offset, chains composed).
TEST(Mimic, ForwardKinematicsEqualsTheCouplingWrittenOut) {
  for (const char* name : {"fourbar_gripper", "mimic_slider"}) {
    const HandModel coupled = Builtin(name);
    const HandModel free = Builtin(name, HandProfile::Mimic::kIndependent);
    ASSERT_EQ(free.NumDof(), coupled.NumDof() + coupled.NumCoupled()) << name;
    for (const double f : {0.0, 0.3, 0.7, 1.0}) {
      const double value = coupled.LowerLimits()[0] + f * (coupled.UpperLimits()[0] - coupled.LowerLimits()[0]);
      Eigen::VectorXd written(free.NumDof());
      for (int d = 0; d < free.NumDof(); ++d) {
        const Joint& j = free.joints()[free.DofJoint(d)];
        if (j.mimic.joint.empty()) {
          written[d] = value;
          continue;
        }
        // Walk the mimic chain by name.
        double m = 1, o = 0;
        const Joint* at = &j;
        while (!at->mimic.joint.empty()) {
          o += m * at->mimic.offset;
          m *= at->mimic.multiplier;
          for (const Joint& k : free.joints()) {
            if (k.name == at->mimic.joint) at = &k;
          }
        }
        written[d] = m * value + o;
      }
      Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
      base.translation() << 0.1, -0.2, 0.3;
      base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
      const Eigen::VectorXd one(Eigen::VectorXd::Constant(1, value));
      const auto Tc = LinkTransforms(coupled, MakePose(coupled, base, one));
      const auto Tf = LinkTransforms(free, MakePose(free, base, written));
      ASSERT_EQ(Tc.size(), Tf.size());
      for (size_t l = 0; l < Tc.size(); ++l) {
        EXPECT_TRUE(Tc[l].isApprox(Tf[l], 1e-12)) << name << " link " << coupled.links()[l].name << " at " << value;
      }
    }
  }
}

TEST(Mimic, FourBarPadsStayParallelAndAPositiveAngleOpens) {
  const HandModel hand = Builtin("fourbar_gripper");
  const HandCheck check = CheckHand(hand, std::nullopt);
  EXPECT_NEAR(check.min_aperture_m, 0.002, 0.001);
  EXPECT_NEAR(check.max_aperture_m, 0.0737, 0.002);
  EXPECT_EQ(hand.links()[check.aperture_links.first].name, "left_inner_finger");
  EXPECT_TRUE(check.warnings.empty()) << check.warnings.front();
  const int pad = hand.LinkIndex("left_inner_finger");
  for (const double v : {0.0, 0.4, 0.8}) {
    const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Constant(1, v)));
    EXPECT_TRUE(T[pad].linear().isApprox(Eigen::Matrix3d::Identity(), 1e-9)) << v;  // parallel jaws
  }
}

// A URDF around one mimic joint `child` of `parent`; `extra` goes inside the child's joint.
std::string MimicUrdf(const std::string& mimic_tag, const std::string& child_limits = "lower=\"-1\" upper=\"1\"",
                      const std::string& parent_type = "revolute") {
  return R"(<robot name="m"><link name="base"/><link name="a"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>
<link name="b"><visual><geometry><box size="0.01 0.01 0.01"/></geometry></visual></link>
<joint name="pj" type=")" + parent_type + R"("><parent link="base"/><child link="a"/><origin xyz="-0.02 0 0"/><axis xyz="0 1 0"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="cj" type="revolute"><parent link="base"/><child link="b"/><origin xyz="0.02 0 0"/><axis xyz="0 1 0"/>
<limit )" + child_limits + R"( effort="1" velocity="1"/>)" + mimic_tag + "</joint></robot>";
}

void ExpectLoadError(const std::string& xml, const std::string& fragment) {
  testing::TempDir dir;
  const auto path = dir.Write("m.urdf", xml);
  try {
    HandModel::Load(path, "m");
    ADD_FAILURE() << "loaded; expected an error containing: " << fragment;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_NE(what.find("m.urdf"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Mimic, BadCouplingsAreRefusedNamingTheFileAndJoint) {
  ExpectLoadError(MimicUrdf(R"(<mimic joint="cj"/>)"), "joint 'cj' mimics itself");
  ExpectLoadError(MimicUrdf(R"(<mimic joint="nope"/>)"), "joint 'cj' mimics 'nope', which the URDF does not have");
  ExpectLoadError(MimicUrdf(R"(<mimic joint="pj"/>)", "lower=\"-1\" upper=\"1\"", "fixed"), "a fixed joint");
  // Within pj's [-1, 1], 2 x pj + 3.5 never enters cj's [-1, 1].
  ExpectLoadError(MimicUrdf(R"(<mimic joint="pj" multiplier="2" offset="3.5"/>)"),
                  "leave 'pj' no range");
  ExpectLoadError(MimicUrdf(R"(<mimic joint="pj" multiplier="0" offset="5"/>)"), "multiplier 0");
}

TEST(Mimic, AMimicCycleIsRefused) {
  std::string xml = MimicUrdf(R"(<mimic joint="pj"/>)");
  const std::string pj_limit = R"(<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)";
  xml.replace(xml.find(pj_limit), pj_limit.size(), R"(<limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="cj"/></joint>)");
  ExpectLoadError(xml, "cycle of mimic joints");
}

// The actuated joint's range shrinks so the coupled joint stays within its own limits, and
// hand-info says so.
TEST(Mimic, ACoupledJointsLimitsNarrowTheActuatedJoint) {
  testing::TempDir dir;
  const HandModel hand =
      HandModel::Load(dir.Write("m.urdf", MimicUrdf(R"(<mimic joint="pj" multiplier="2" offset="0.5"/>)")), "m");
  ASSERT_EQ(hand.NumDof(), 1);
  // 2 pj + 0.5 within [-1, 1]  <=>  pj within [-0.75, 0.25].
  EXPECT_DOUBLE_EQ(hand.LowerLimits()[0], -0.75);
  EXPECT_DOUBLE_EQ(hand.UpperLimits()[0], 0.25);
  EXPECT_DOUBLE_EQ(hand.joints()[hand.DofJoint(0)].urdf_lower, -1);
  const HandCheck check = CheckHand(hand, std::nullopt);
  ASSERT_FALSE(check.warnings.empty());
  EXPECT_NE(check.warnings.front().find("joint 'pj' is limited to [-0.75, 0.25]"), std::string::npos) << check.warnings.front();
}

// Issue 47: limits that contradict the multiplier ([0, 1] on a joint that mimics [-1, 1] with
// multiplier -1 leaves only 0) stop the load with the way on; the profile's "mimic_limits":
// "follow" takes it, the coupled joint moving wherever its actuated joint takes it, and
// hand-info says so.
TEST(Mimic, LimitsThatContradictTheMultiplierOfferToFollowIt) {
  testing::TempDir dir;
  const std::string xml =
      MimicUrdf(R"(<mimic joint="pj" multiplier="-1"/>)", "lower=\"0\" upper=\"1\"");
  std::string narrowed = xml;
  narrowed.replace(narrowed.find(R"(<limit lower="-1" upper="1")"), 27,
                   R"(<limit lower="0" upper="1")");
  ExpectLoadError(narrowed, "\"mimic_limits\": \"follow\"");
  ExpectLoadError(narrowed, "m.profile.json beside the URDF");
  const auto path = dir.Write("m.urdf", narrowed);
  HandProfile follow;
  follow.mimic_limits = HandProfile::MimicLimits::kFollow;
  const HandModel hand = HandModel::Load(path, "m", follow);
  EXPECT_DOUBLE_EQ(hand.LowerLimits()[0], 0);
  EXPECT_DOUBLE_EQ(hand.UpperLimits()[0], 1);
  for (const Joint& j : hand.joints()) {
    if (j.name != "cj") continue;
    EXPECT_DOUBLE_EQ(j.lower, -1);  // the image of [0, 1] under -1 x
    EXPECT_DOUBLE_EQ(j.upper, 0);
    EXPECT_DOUBLE_EQ(j.urdf_lower, 0);
  }
  const HandCheck check = CheckHand(hand, std::nullopt);
  bool warned = false;
  for (const std::string& w : check.warnings)
    warned = warned || w.find("joint 'cj' follows 'pj'") != std::string::npos;
  EXPECT_TRUE(warned);
  // The profile beside the URDF is what loading by path reads.
  dir.Write("m.profile.json", R"({"mimic_limits": "follow"})");
  EXPECT_EQ(LoadHand(path.string(), std::nullopt).UpperLimits()[0], 1);
  dir.Write("m.profile.json", R"({"mimic_limits": "loose"})");
  try {
    LoadHand(path.string(), std::nullopt);
    ADD_FAILURE() << "a bad mimic_limits loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.profile.json: mimic_limits must be"), std::string::npos)
        << e.what();
  }
}

// The bundled parallel_flip gripper is such a URDF; its profile follows the multiplier.
TEST(Mimic, TheBundledFlippedGripperFollowsItsMultiplier) {
  const HandModel hand = LoadHand("parallel_flip", std::nullopt);
  ASSERT_EQ(hand.NumDof(), 1);
  EXPECT_EQ(hand.profile().mimic_limits, HandProfile::MimicLimits::kFollow);
  EXPECT_DOUBLE_EQ(hand.UpperLimits()[0], 0.04);
  HandSource source = ResolveHand("parallel_flip", std::nullopt);
  source.profile.mimic_limits = HandProfile::MimicLimits::kNarrow;
  EXPECT_THROW(HandModel::Load(source.urdf, source.name, source.profile), Error);
}

// A hand whose limits keep the jaws apart gets a warning naming the narrowest opening.
TEST(Mimic, AHandThatCannotCloseIsWarnedAbout) {
  testing::TempDir dir;
  std::string xml = MimicUrdf(R"(<mimic joint="pj" multiplier="-1"/>)");
  // Both boxes turn about y at x = -+2 cm: their gap never drops below ~3 cm.
  const HandModel hand = HandModel::Load(dir.Write("m.urdf", xml), "m");
  const HandCheck check = CheckHand(hand, std::nullopt);
  EXPECT_GT(check.min_aperture_m, kWarnMinAperture);
  bool warned = false;
  for (const std::string& w : check.warnings) warned = warned || w.find("never come closer than") != std::string::npos;
  EXPECT_TRUE(warned);
}

// keypoints suggest on the mimic hands: the fingertip keypoints sit on the jaws' inner faces,
// facing each other, nearly mirror images across the hand (the clouds are random samples, so
// not exactly); a four-bar's inner knuckles are bars of the linkage, not fingers.
TEST(Mimic, SuggestedKeypointsFaceEachOtherOnTheJaws) {
  for (const char* name : {"fourbar_gripper", "mimic_slider"}) {
    const HandModel hand = Builtin(name);
    const HandCloud cloud = SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed);
    const KeypointSet set = SuggestKeypoints(hand, cloud);
    const auto T = LinkTransforms(hand, RestPose(hand));
    const auto p = KeypointPositions(hand, set, T);
    for (const LinkPoint& k : set.keypoints) EXPECT_EQ(k.link.find("inner_knuckle"), std::string::npos) << name;
    const Eigen::Vector3d a = p.row(0).transpose(), b = p.row(1).transpose();
    EXPECT_NE(set.keypoints[0].link, set.keypoints[1].link) << name;
    EXPECT_LT(std::abs(a.x() + b.x()), 0.005) << name << ": " << a.transpose() << " / " << b.transpose();
    EXPECT_LT(std::abs(a.z() - b.z()), 0.005) << name;
    EXPECT_GT(a.z(), 0.04) << name << ": the tips are up the jaws, not at their roots";
    // Each tip's surface normal points at the other tip.
    for (int k : {0, 1}) {
      const int v = NearestCloudVertex(cloud, T, p.row(k).transpose());
      const Eigen::Vector3d n = T[cloud.link[v]].linear() * cloud.n_link.row(v).transpose();
      const Eigen::Vector3d to_other = (k == 0 ? b - a : a - b).normalized();
      EXPECT_GT(n.dot(to_other), 0.7) << name << " keypoint " << k;
    }
  }
}

TEST(Mimic, DataSetHandsKeepTheirMimicJointsAsDofs) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const char* name : {"ezgripper", "barrett"}) {
    const HandModel hand = LoadHand(name, data);
    EXPECT_EQ(hand.NumCoupled(), 0) << name;
    EXPECT_FALSE(CheckHand(hand, std::nullopt).independent_mimics.empty()) << name;
  }
}

}  // namespace
}  // namespace geomatch
