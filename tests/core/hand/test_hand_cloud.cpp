#include <gtest/gtest.h>

#include "core/geometry/kd_tree.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

TEST(HandCloud, ThousandPointsOnTheRestPoseSurfaceFollowingTheJoints) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const Eigen::VectorXd rest = RestPose(hand);
  const HandCloud cloud = SampleHandCloud(hand, rest, kHandCloudSize, 1);
  ASSERT_EQ(cloud.Size(), 1000);
  // At rest, each world point lies on the merged rest-pose mesh (within sampling tolerance of a
  // dense reference sample).
  const auto T = LinkTransforms(hand, rest);
  const PointCloud world = HandCloudInWorld(cloud, T);
  const KdTree dense(HandCloudInWorld(SampleHandCloud(hand, rest, 60000, 2), T).points);
  for (int i = 0; i < world.Size(); ++i) {
    double d2 = 0;
    dense.NearestOne(world.points.row(i).transpose(), &d2);
    EXPECT_LT(std::sqrt(d2), 0.003);
  }
  // Every link with geometry receives points.
  std::vector<int> per_link(hand.links().size(), 0);
  for (int l : cloud.link) ++per_link[l];
  for (size_t l = 0; l < per_link.size(); ++l) EXPECT_GT(per_link[l], 0) << hand.links()[l].name;
  // Bending a finger moves only that finger's points.
  Eigen::VectorXd bent = hand.RestJoints();
  bent[2] += 0.4;  // b_base_joint
  const PointCloud moved =
      HandCloudInWorld(cloud, LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), bent)));
  for (int i = 0; i < cloud.Size(); ++i) {
    const std::string& link = hand.links()[cloud.link[i]].name;
    const double shift = (moved.points.row(i) - world.points.row(i)).norm();
    if (link[0] == 'b') {
      EXPECT_GT(shift, 1e-4) << link;
    } else {
      EXPECT_EQ(shift, 0) << link;
    }
  }
}

TEST(HandCloud, DeterministicForASeed) {
  const HandModel hand = LoadHand("gripper2", std::nullopt);
  const HandCloud a = SampleHandCloud(hand, RestPose(hand), 500, 4);
  const HandCloud b = SampleHandCloud(hand, RestPose(hand), 500, 4);
  EXPECT_EQ(a.p_link, b.p_link);
  EXPECT_EQ(a.link, b.link);
}

}  // namespace
}  // namespace geomatch
