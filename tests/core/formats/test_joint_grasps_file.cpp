// The joint-name grasps file: what another tool writes becomes a grasps-file entry of the hand,
// and back, keeping q; bad files get one-line errors naming the file and the grasp; DexGraspNet's
// qpos maps onto the Shadow hand's joint names.
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/formats/dexgraspnet_qpos.h"
#include "core/formats/joint_grasps_file.h"
#include "core/hand/kinematics.h"
#include "core/hand/rotation6d.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

HandModel Builtin(const std::string& name) { return LoadHand(name, std::nullopt); }

// Reads `text` as a joint-name file of `hand` and converts every grasp; the error, or "".
std::string ErrorOf(const TempDir& dir, const std::string& text, const HandModel& hand) {
  const auto path = dir.Write("joints.json", text);
  try {
    const JointGraspsFile file = ReadJointGraspsFile(path);
    for (size_t i = 0; i < file.grasps.size(); ++i) {
      JointGraspToEntry(hand, file.hand, file.grasps[i],
                        path.string() + ": grasp " + std::to_string(i));
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

constexpr const char* kGripper2 = R"({"hand": "gripper2", "grasps": [{"object": "box",
  "base": {"translation": [0.01, -0.02, 0.1], "quaternion": [0.9238795325, 0, 0.3826834324, 0]},
  "joints": {"left_finger_joint": 0.01, "right_finger_joint": 0.02}}]})";

TEST(JointGraspsFile, ReadsAQuaternionBaseAndJointsByName) {
  TempDir dir;
  const HandModel hand = Builtin("gripper2");
  const auto path = dir.Write("g.json", kGripper2);
  const JointGraspsFile file = ReadJointGraspsFile(path);
  ASSERT_EQ(file.grasps.size(), 1u);
  const GraspEntry g = JointGraspToEntry(hand, file.hand, file.grasps[0], "g");
  EXPECT_EQ(g.hand, "gripper2");
  EXPECT_EQ(g.object, "box");
  const Eigen::Isometry3d T = BaseTransform(g.q);
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.01, -0.02, 0.1)));
  // 45 degrees about y.
  EXPECT_NEAR(T.linear()(0, 2), std::sqrt(0.5), 1e-9);
  for (int d = 0; d < hand.NumDof(); ++d) {
    const std::string& name = hand.joints()[hand.DofJoint(d)].name;
    EXPECT_DOUBLE_EQ(g.q[kPoseJoints + d], name == "left_finger_joint" ? 0.01 : 0.02) << name;
  }
}

TEST(JointGraspsFile, ImportedThenExportedKeepsQ) {
  // gripper3's three fingers, a turned base, and a pose written back by name then read again.
  TempDir dir;
  const HandModel hand = Builtin("gripper3");
  GraspEntry entry;
  entry.hand = "gripper3";
  entry.object = "torus";
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.03, -0.01, 0.12);
  entry.q = MakePose(hand, T, hand.LowerLimits() + 0.3 * (hand.UpperLimits() - hand.LowerLimits()));
  JointGraspsFile out{"gripper3", {EntryToJointGrasp(hand, entry)}};
  WriteJointGraspsFile(dir / "out.json", out);
  const JointGraspsFile back = ReadJointGraspsFile(dir / "out.json");
  const GraspEntry again = JointGraspToEntry(hand, back.hand, back.grasps[0], "out");
  ASSERT_EQ(again.q.size(), entry.q.size());
  EXPECT_LT((again.q - entry.q).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(again.object, "torus");
  // Written in the hand's joint order, every moving joint by name.
  EXPECT_EQ(back.grasps[0].joints.size(), static_cast<size_t>(hand.NumDof()));
  EXPECT_EQ(back.grasps[0].joints.front().first, hand.joints()[hand.DofJoint(0)].name);
}

TEST(JointGraspsFile, ABaseLinkPlacesThatLinkNotTheRoot) {
  TempDir dir;
  const HandModel hand = Builtin("gripper3");
  const std::string link = hand.links()[1].name;
  GraspEntry entry;
  entry.hand = "gripper3";
  entry.object = "box";
  entry.q = RestPose(hand);
  entry.q.head<3>() << 0.02, 0.03, 0.04;
  JointGrasp g = EntryToJointGrasp(hand, entry);
  g.base_link = link;
  g.T_world_base = LinkTransforms(hand, entry.q)[1];
  const GraspEntry back = JointGraspToEntry(hand, "gripper3", g, "g");
  EXPECT_LT((back.q - entry.q).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(JointGraspsFile, CoupledJointsAreCheckedAgainstTheirActuatedJoint) {
  TempDir dir;
  const HandModel hand = Builtin("mimic_slider");  // right_finger_joint = -1 x left_finger_joint
  const std::string head = R"({"hand": "mimic_slider", "grasps": [{"object": "box",
    "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "joints": )";
  EXPECT_EQ(ErrorOf(dir, head + R"({"left_finger_joint": 0.01}}]})", hand), "");
  EXPECT_EQ(
      ErrorOf(dir, head + R"({"left_finger_joint": 0.01, "right_finger_joint": -0.01}}]})", hand),
      "");
  const std::string bad =
      ErrorOf(dir, head + R"({"left_finger_joint": 0.01, "right_finger_joint": 0.01}}]})", hand);
  EXPECT_NE(
      bad.find(
          "joints.json: grasp 0: coupled joint 'right_finger_joint' is 0.01, but its coupling to "
          "'left_finger_joint' makes it -0.01"),
      std::string::npos)
      << bad;
}

TEST(JointGraspsFile, BadFilesAreOneLineErrorsNamingTheFileAndTheGrasp) {
  TempDir dir;
  const HandModel hand = Builtin("gripper2");
  const std::string ok =
      R"({"object": "box", "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    "joints": {"left_finger_joint": 0.01, "right_finger_joint": 0.01}})";
  auto file = [&](const std::string& second) {
    return R"({"hand": "gripper2", "grasps": [)" + ok + ", " + second + "]}";
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"object": "box", "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
          "joints": {"left_finger_joint": 0.01, "right_finger_joint": 0.01, "thumb": 0.2}})",
       "grasp 1: unknown joint 'thumb' (hand 'gripper2' has: left_finger_joint, "
       "right_finger_joint)"},
      {R"({"object": "box", "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
          "joints": {"left_finger_joint": 0.01}})",
       "grasp 1: missing actuated joint 'right_finger_joint'"},
      {R"({"object": "box", "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
          "joints": {"left_finger_joint": "wide", "right_finger_joint": 0}})",
       "grasp 1: joint 'left_finger_joint' is not a number"},
      {R"({"object": "box", "base": {"translation": [0, 0, 0], "rotation": [[1, 0, 0], [0, 2, 0], [0, 0, 1]]},
          "joints": {}})",
       "grasp 1: base.rotation is not a rotation"},
      {R"({"object": "box", "base": {"translation": [0, 0, 0], "quaternion": [2, 0, 0, 0]}, "joints": {}})",
       "grasp 1: base.quaternion is not of unit length"},
      {R"({"object": "box", "base": {"translation": [0, 0, 0]}, "joints": {}})",
       "grasp 1: base needs one of \"rotation\""},
      {R"({"object": "box", "base": {"link": "wrist", "translation": [0, 0, 0], "quaternion": [1, 0, 0, 0]},
          "joints": {"left_finger_joint": 0.01, "right_finger_joint": 0.01}})",
       "grasp 1: unknown base link 'wrist'"},
      {R"({"base": {"translation": [0, 0, 0], "quaternion": [1, 0, 0, 0]}, "joints": {}})",
       "grasp 1: needs an \"object\" name"},
  };
  for (const auto& [second, want] : cases) {
    const std::string error = ErrorOf(dir, file(second), hand);
    EXPECT_NE(error.find("joints.json: " + want), std::string::npos)
        << "want: " << want << "\n got: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  EXPECT_NE(ErrorOf(dir, R"({"hand": "gripper2", "grasps": []})", hand).find("no grasps"),
            std::string::npos);
  // JSON has no non-finite numbers: the parser refuses an overflow, naming the file.
  const std::string overflow =
      ErrorOf(dir, file(R"({"object": "box", "base": {"translation": [0, 0, 1e999],
      "quaternion": [1, 0, 0, 0]}, "joints": {}})"),
              hand);
  EXPECT_NE(overflow.find("joints.json: invalid JSON"), std::string::npos) << overflow;
}

TEST(DexGraspNetQpos, EulerAnglesAreStaticXyz) {
  // transforms3d's euler2mat(rx, ry, rz, 'sxyz') turns about x first, then y, then z, all fixed.
  const Eigen::Matrix3d R = EulerStaticXyz(M_PI / 2, 0, M_PI / 2);
  // x -> (about x) x -> (about z) y; z -> (about x) -y -> (about z) x.
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
}

std::map<std::string, double> ShadowQpos() {
  std::map<std::string, double> qpos = {{"WRJTx", 0.01}, {"WRJTy", -0.02}, {"WRJTz", 0.15},
                                        {"WRJRx", 0.3},  {"WRJRy", -0.2},  {"WRJRz", 1.1}};
  int k = 0;
  for (const char* finger : {"FF", "MF", "RF", "LF", "TH"}) {
    const int joints = std::string(finger) == "LF" || std::string(finger) == "TH" ? 5 : 4;
    for (int j = joints - 1; j >= 0; --j)
      qpos["robot0:" + std::string(finger) + "J" + std::to_string(j)] = 0.01 * ++k;
  }
  return qpos;
}

TEST(DexGraspNetQpos, MapsOntoTheShadowHandsNamesWithFlippedAxesAndNoWrist) {
  const JointGrasp g = DexGraspNetToJointGrasp(ShadowQpos(), "mug", "f.npy: grasp 0");
  EXPECT_EQ(g.base_link, "palm");
  EXPECT_TRUE(g.T_world_base.translation().isApprox(Eigen::Vector3d(0.01, -0.02, 0.15)));
  std::map<std::string, double> by_name(g.joints.begin(), g.joints.end());
  ASSERT_EQ(by_name.size(), 24u);
  EXPECT_DOUBLE_EQ(by_name["WRJ2"], 0);
  EXPECT_DOUBLE_EQ(by_name["WRJ1"], 0);
  EXPECT_DOUBLE_EQ(by_name["FFJ4"], -0.01);  // robot0:FFJ3, axis flipped
  EXPECT_DOUBLE_EQ(by_name["FFJ1"], 0.04);   // robot0:FFJ0
  EXPECT_DOUBLE_EQ(by_name["LFJ5"], 0.13);   // robot0:LFJ4
  EXPECT_DOUBLE_EQ(by_name["THJ1"], -0.22);  // robot0:THJ0, axis flipped
}

TEST(DexGraspNetQpos, MissingUnknownAndNonFiniteKeysAreErrors) {
  auto error = [](std::map<std::string, double> qpos) {
    try {
      DexGraspNetToJointGrasp(qpos, "mug", "f.npy: grasp 3");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto qpos = ShadowQpos();
  qpos.erase("robot0:MFJ2");
  EXPECT_NE(error(qpos).find("f.npy: grasp 3: qpos has no 'robot0:MFJ2'"), std::string::npos)
      << error(qpos);
  qpos = ShadowQpos();
  qpos["joint_0.0"] = 0;
  EXPECT_NE(error(qpos).find("'joint_0.0', which is no joint"), std::string::npos) << error(qpos);
  qpos = ShadowQpos();
  qpos["WRJRy"] = std::nan("");
  EXPECT_NE(error(qpos).find("'WRJRy' is not finite"), std::string::npos) << error(qpos);
}

TEST(DexGraspNetQpos, PlacesThePalmOfTheDataSetsShadowHand) {
  GEOMATCH_REQUIRE_DATA(root);
  const HandModel hand = LoadHand("shadowhand", root);
  const JointGrasp g = DexGraspNetToJointGrasp(ShadowQpos(), "mug", "f.npy: grasp 0");
  const GraspEntry entry = JointGraspToEntry(hand, "shadowhand", g, "f.npy: grasp 0");
  const Eigen::Isometry3d palm = LinkTransforms(hand, entry.q)[hand.LinkIndex("palm")];
  EXPECT_LT((palm.matrix() - g.T_world_base.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  const JointGrasp back = EntryToJointGrasp(hand, entry);
  const GraspEntry again = JointGraspToEntry(hand, "shadowhand", back, "back");
  EXPECT_LT((again.q - entry.q).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace geomatch
