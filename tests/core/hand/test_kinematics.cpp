#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/hand/kinematics.h"
#include "core/hand/rotation6d.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

// A random pose: base anywhere near the origin, any rotation, joints within limits.
Eigen::VectorXd RandomPose(const HandModel& hand, Rng& rng) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << rng.Normal() * 0.1, rng.Normal() * 0.1, rng.Normal() * 0.1;
  T.linear() = Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal())
                   .normalized()
                   .toRotationMatrix();
  Eigen::VectorXd joints(hand.NumDof());
  for (int d = 0; d < hand.NumDof(); ++d) {
    joints[d] = hand.LowerLimits()[d] + rng.Uniform() * (hand.UpperLimits()[d] - hand.LowerLimits()[d]);
  }
  return MakePose(hand, T, joints);
}

// Checks d p / d q of points on every link against central differences.
void ExpectJacobiansMatchFiniteDifferences(const HandModel& hand, uint64_t seed) {
  Rng rng(seed);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = RandomPose(hand, rng);
    const auto T = LinkTransforms(hand, q);
    for (int link = 0; link < static_cast<int>(hand.links().size()); ++link) {
      const Eigen::Vector3d p_link(rng.Normal() * 0.02, rng.Normal() * 0.02, rng.Normal() * 0.02);
      const auto J = PointJacobian(hand, T, q, link, p_link);
      for (int i = 0; i < q.size(); ++i) {
        const double h = 1e-6;
        Eigen::VectorXd plus = q, minus = q;
        plus[i] += h;
        minus[i] -= h;
        const Eigen::Vector3d fd =
            (LinkTransforms(hand, plus)[link] * p_link - LinkTransforms(hand, minus)[link] * p_link) /
            (2 * h);
        EXPECT_LT((J.col(i) - fd).norm(), 1e-6)
            << hand.name() << " link " << hand.links()[link].name << " column " << i;
      }
    }
  }
}

TEST(Kinematics, ParallelGripperFingersSlideAlongX) {
  const HandModel hand = LoadHand("gripper2", std::nullopt);
  ASSERT_EQ(hand.NumDof(), 2);
  Eigen::VectorXd joints(2);
  joints << 0.01, 0.03;
  const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints));
  const int left = hand.LinkIndex("left_finger");
  const int right = hand.LinkIndex("right_finger");
  EXPECT_TRUE(T[left].translation().isApprox(Eigen::Vector3d(-0.045 + 0.01, 0, 0.01)));
  EXPECT_TRUE(T[right].translation().isApprox(Eigen::Vector3d(0.045 - 0.03, 0, 0.01)));
}

TEST(Kinematics, BasePlacementMovesEveryLinkRigidly) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() << 0.1, -0.2, 0.3;
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const auto T0 = LinkTransforms(hand, RestPose(hand));
  const auto T1 = LinkTransforms(hand, MakePose(hand, base, hand.RestJoints()));
  for (size_t l = 0; l < T0.size(); ++l) EXPECT_TRUE((base * T0[l]).isApprox(T1[l], 1e-12));
}

TEST(Kinematics, RevoluteFingerFlexesTowardsThePalmAxis) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  Eigen::VectorXd open = hand.RestJoints(), closed = hand.RestJoints();
  open.setZero();
  closed.setZero();
  closed[0] = 0.3;  // a_base_joint
  const int tip = hand.LinkIndex("a_distal");
  auto radial = [&](const Eigen::VectorXd& joints) {
    const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints));
    return (T[tip] * Eigen::Vector3d(0, 0, 0.04)).head<2>().norm();
  };
  EXPECT_LT(radial(closed), radial(open));
}

// The mimic hands too: a coupled joint's motion lands in its actuated joint's column.
TEST(Kinematics, JacobiansMatchFiniteDifferencesOnBuiltinHands) {
  for (const char* name : {"gripper2", "gripper3", "fourbar_gripper", "mimic_slider"}) {
    ExpectJacobiansMatchFiniteDifferences(LoadHand(name, std::nullopt), 11);
  }
}

TEST(Kinematics, JacobiansMatchFiniteDifferencesOnDataHands) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    ExpectJacobiansMatchFiniteDifferences(LoadHand(info.name, data), 5);
  }
}

TEST(Kinematics, RejectsWrongSizeAndNonFinitePoses) {
  const HandModel hand = LoadHand("gripper2", std::nullopt);
  EXPECT_THROW(LinkTransforms(hand, Eigen::VectorXd::Zero(5)), Error);
  Eigen::VectorXd q = RestPose(hand);
  q[9] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LinkTransforms(hand, q), Error);
  EXPECT_THROW(MakePose(hand, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(3)), Error);
}

TEST(Kinematics, RestPoseFollowsTheProfileFraction) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const Eigen::VectorXd mid = 0.5 * (hand.LowerLimits() + hand.UpperLimits());
  EXPECT_TRUE(hand.RestJoints().isApprox(mid));
  const Eigen::VectorXd q = RestPose(hand);
  EXPECT_TRUE(q.head<3>().isZero());
  EXPECT_TRUE(RotationFrom6d(q.segment<6>(3)).isApprox(Eigen::Matrix3d::Identity()));
}

}  // namespace
}  // namespace geomatch
