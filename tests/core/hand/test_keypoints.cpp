#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/hand/keypoint_reach.h"
#include "core/hand/keypoints.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

using testing::TempDir;

KeypointSet SixOnGripper() {
  KeypointSet set;
  set.hand = "gripper3";
  for (const char* link : {"a_distal", "b_distal", "c_distal", "a_proximal", "b_proximal"}) {
    set.keypoints.push_back({link, Eigen::Vector3d(-0.007, 0, 0.03)});
  }
  set.keypoints.push_back({"palm", Eigen::Vector3d(0.005, 0, 0.01)});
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

TEST(Keypoints, APointFarFromItsLinkIsRefusedWithItsDistance) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  KeypointSet set = SixOnGripper();
  set.keypoints[3].p_link.x() += 0.05;  // 5 cm off a_proximal: a wrong frame or unit
  ExpectError([&] { ValidateKeypoints(set, hand, "kp.json"); }, "kp.json: keypoint 3: point is");
  ExpectError([&] { ValidateKeypoints(set, hand, "kp.json"); }, "outside the box of link 'a_proximal'");
  set = SixOnGripper();
  set.palm_center->p_link = Eigen::Vector3d(0, 0, 1000);  // 1 km
  ExpectError([&] { ValidateKeypoints(set, hand, "kp.json"); }, "kp.json: palm_center: point is");
  set = SixOnGripper();
  set.keypoints[3].p_link.x() += 0.005;  // within the allowance
  EXPECT_NO_THROW(ValidateKeypoints(set, hand, "kp.json"));
}

// The reach table bounds every configuration of the hand, not only the ones it was drawn from.
TEST(Keypoints, ReachBoundsTheDistancesOfEveryJointConfiguration) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet set = SixOnGripper();
  const KeypointReach reach = ComputeKeypointReach(hand, set);
  EXPECT_EQ(reach.min_m, reach.min_m.transpose());
  EXPECT_EQ(reach.max_m, reach.max_m.transpose());
  // Fresh configurations (another seed, including the joint limits themselves).
  const Eigen::VectorXd lower = hand.LowerLimits(), upper = hand.UpperLimits();
  std::vector<Eigen::VectorXd> configs = {lower, upper, hand.RestJoints()};
  for (int s = 0; s < 200; ++s) {
    Eigen::VectorXd j = lower;
    for (int d = 0; d < hand.NumDof(); ++d) j[d] += (0.5 + 0.5 * std::sin(7.3 * s + d)) * (upper[d] - lower[d]);
    configs.push_back(j);
  }
  for (const Eigen::VectorXd& j : configs) {
    const auto p = KeypointPositions(hand, set, LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), j)));
    for (int a = 0; a < kNumKeypoints; ++a) {
      for (int b = 0; b < kNumKeypoints; ++b) {
        if (a == b) continue;
        EXPECT_TRUE(reach.Admits(a, b, (p.row(a) - p.row(b)).norm(), 0.002)) << a << "-" << b;
      }
    }
  }
  // Fingertips a and b (keypoints 0 and 1) move relative to each other: a real range, with
  // nothing admitted well beyond it.
  EXPECT_GT(reach.max_m(0, 1) - reach.min_m(0, 1), 0.02);
  EXPECT_FALSE(reach.Admits(0, 1, reach.max_m(0, 1) + 0.05, 0.01));
  EXPECT_TRUE(reach.Admits(0, 1, 0.5 * (reach.min_m(0, 1) + reach.max_m(0, 1)), 0));
  KeypointSet five = set;
  five.keypoints.pop_back();
  EXPECT_THROW(ComputeKeypointReach(hand, five), Error);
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
