#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

KeypointSet SixOnGripper() {
  KeypointSet set;
  set.hand = "gripper3";
  for (const char* link : {"a_distal", "b_distal", "c_distal", "a_proximal", "b_proximal", "palm"}) {
    set.keypoints.push_back({link, Eigen::Vector3d(-0.007, 0, 0.03)});
  }
  set.palm_center = LinkPoint{"palm", Eigen::Vector3d(0, 0, 0.01)};
  return set;
}

void ExpectError(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error, expected '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Keypoints, SaveLoadRoundTripAndMoveWithTheJoints) {
  TempDir dir;
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  SaveKeypoints(dir / "kp.json", SixOnGripper(), hand);
  const KeypointSet back = LoadKeypoints(dir / "kp.json", hand);
  ASSERT_EQ(back.keypoints.size(), 6u);
  EXPECT_EQ(back.keypoints[2].link, "c_distal");
  ASSERT_TRUE(back.palm_center);
  const auto rest = KeypointPositions(hand, back, LinkTransforms(hand, RestPose(hand)));
  Eigen::VectorXd bent = hand.RestJoints();
  bent[1] += 0.5;  // a_tip_joint
  const auto moved = KeypointPositions(
      hand, back, LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), bent)));
  EXPECT_GT((moved.row(0) - rest.row(0)).norm(), 0.005);   // on a_distal
  EXPECT_LT((moved.row(1) - rest.row(1)).norm(), 1e-12);   // on b_distal
}

TEST(Keypoints, ValidationNamesTheProblem) {
  TempDir dir;
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  KeypointSet five = SixOnGripper();
  five.keypoints.pop_back();
  ExpectError([&] { SaveKeypoints(dir / "x.json", five, hand); }, "expected 6 keypoints, got 5");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  KeypointSet unknown = SixOnGripper();
  unknown.keypoints[3].link = "thumb";
  ExpectError([&] { ValidateKeypoints(unknown, hand, "kp"); }, "unknown link 'thumb'");
  KeypointSet other = SixOnGripper();
  other.hand = "barrett";
  ExpectError([&] { ValidateKeypoints(other, hand, "kp"); }, "for hand 'barrett'");

  const auto bad_json = dir.Write("bad.json", "{\"keypoints\": [ {\"link\": \"palm\", ");
  ExpectError([&] { LoadKeypoints(bad_json, hand); }, "invalid JSON at line 1");
  const auto inf = dir.Write("inf.json", R"({"keypoints": [{"link": "palm", "point": [0, 1e999, 0]},
    {"link": "palm", "point": [0, 0, 0]}, {"link": "palm", "point": [0, 0, 0]},
    {"link": "palm", "point": [0, 0, 0]}, {"link": "palm", "point": [0, 0, 0]},
    {"link": "palm", "point": [0, 0, 0]}]})");
  ExpectError([&] { LoadKeypoints(inf, hand); }, inf.string());
  const auto short_point = dir.Write("short.json", R"({"keypoints": [{"link": "palm", "point": [0, 0]}]})");
  ExpectError([&] { LoadKeypoints(short_point, hand); }, "keypoint 0");
}

}  // namespace
}  // namespace geomatch
