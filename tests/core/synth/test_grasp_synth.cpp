// Grasp synthesis on the bundled hands and objects: what it keeps holds, what it rejects says
// why, and a seed always gives the same grasp.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/synth/grasp_synth.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

struct Bundled {
  explicit Bundled(const std::string& hand_name, const std::string& object_name)
      : hand(LoadHand(hand_name, std::nullopt)),
        keypoints(LoadKeypoints(*DefaultKeypointFile(hand), hand)),
        synth(hand, keypoints),
        object(MakeSynthObject(object_name, LoadMesh(ResolveObject(object_name, std::nullopt)))) {}
  HandModel hand;
  KeypointSet keypoints;
  SynthHand synth;
  SynthObject object;
};

TEST(SynthHand, FindsTheFingersAndTheirInnerSurfaces) {
  const Bundled b("gripper3", "sphere");
  // Three fingers and the palm, each with inward-facing candidates.
  ASSERT_EQ(b.synth.fingers().size(), 4u);
  const auto T = LinkTransforms(b.hand, RestPose(b.hand));
  const Eigen::Vector3d centre = KeypointPositions(b.hand, b.keypoints, T).colwise().mean().transpose();
  for (const auto& finger : b.synth.fingers()) {
    EXPECT_GE(finger.size(), 3u);
    for (const auto& c : finger) {
      const Eigen::Vector3d p = T[c.link] * c.p_link, n = T[c.link].linear() * c.n_link;
      EXPECT_GT(n.dot(centre - p), 0.0);
    }
  }
  // Links of different fingers may collide; a link with itself never.
  const int a = b.hand.LinkIndex("a_distal"), c = b.hand.LinkIndex("c_distal");
  EXPECT_TRUE(b.synth.MayCollide(a, c));
  EXPECT_FALSE(b.synth.MayCollide(a, a));
  EXPECT_FALSE(b.synth.sphere_pairs().empty());
}

// Distance from p to the nearest row of `points`.
double Nearest(const Eigen::Matrix<double, Eigen::Dynamic, 3>& points, const Eigen::Vector3d& p) {
  return (points.rowwise() - p.transpose()).rowwise().norm().minCoeff();
}

TEST(SynthHand, AKeypointRadiusKeepsOnlyCandidatesNearTheGroupsKeypoints) {
  const Bundled b("gripper3", "sphere");
  SynthOptions options;
  options.keypoint_radius = 0.015;
  const SynthHand near(b.hand, b.keypoints, options);
  const auto T = LinkTransforms(b.hand, RestPose(b.hand));
  const auto keypoints = KeypointPositions(b.hand, b.keypoints, T);
  // Every gripper3 finger and its palm carry a keypoint, so all four groups stay, each with
  // candidates from the denser cloud near its keypoints only.
  ASSERT_EQ(near.fingers().size(), 4u);
  for (const auto& group : near.fingers()) {
    EXPECT_GE(group.size(), 3u);
    for (const auto& c : group) {
      EXPECT_LE(Nearest(keypoints, T[c.link] * c.p_link), options.keypoint_radius + 1e-12);
    }
  }
  // Without a radius some candidates lie farther from every keypoint (the whole inner surface).
  double farthest = 0;
  for (const auto& group : b.synth.fingers()) {
    for (const auto& c : group) {
      farthest = std::max(farthest, Nearest(keypoints, T[c.link] * c.p_link));
    }
  }
  EXPECT_GT(farthest, options.keypoint_radius);
  // A group with fewer than three inward-facing points that near its keypoints is dropped: at
  // 12 mm, finger a (one keypoint, on its distal link).
  SynthOptions tight;
  tight.keypoint_radius = 0.012;
  EXPECT_EQ(SynthHand(b.hand, b.keypoints, tight).fingers().size(), 3u);
  // Kept grasps then touch with the keypoints' neighbourhoods: each contact is that near a keypoint.
  int kept = 0;
  for (int attempt = 0; attempt < 8 && kept < 2; ++attempt) {
    const SynthCandidate c = SynthesizeGrasp(near, b.object, AttemptSeed(0, "gripper3", "sphere", attempt), options);
    if (!c.kept) continue;
    ++kept;
    const auto at = KeypointPositions(b.hand, b.keypoints, LinkTransforms(b.hand, c.q));
    for (const Eigen::Vector3d& contact : c.contacts) EXPECT_LE(Nearest(at, contact), options.keypoint_radius + 1e-9);
  }
  EXPECT_GE(kept, 1);
}

TEST(Synthesis, KeptGraspsHoldAndRespectTheGates) {
  const Bundled b("gripper2", "box");
  const SynthOptions options;
  int kept = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const SynthCandidate c = SynthesizeGrasp(b.synth, b.object, AttemptSeed(0, "gripper2", "box", attempt), options);
    ASSERT_EQ(c.q.size(), PoseSize(b.hand));
    EXPECT_EQ(c.kept, c.gated && c.test.success);
    EXPECT_EQ(c.kept, c.rejection.empty()) << c.rejection;
    if (!c.kept) continue;
    ++kept;
    EXPECT_LE(c.energy.distance, options.max_contact_distance);
    EXPECT_LE(c.energy.penetration, options.max_penetration);
    // The kept pose holds when tested again from scratch, and its joints are within limits.
    EXPECT_TRUE(RunShakeTest(b.synth.sim_hand(), b.object.sim, c.q).success);
    const Eigen::VectorXd joints = c.q.tail(b.hand.NumDof());
    EXPECT_TRUE((joints.array() >= b.hand.LowerLimits().array() - 1e-12).all());
    EXPECT_TRUE((joints.array() <= b.hand.UpperLimits().array() + 1e-12).all());
  }
  EXPECT_GE(kept, 3);  // measured: 9 of 12 attempts are kept
}

TEST(Synthesis, TheSameSeedGivesTheSameGrasp) {
  const Bundled b("gripper3", "sphere");
  const uint64_t seed = AttemptSeed(3, "gripper3", "sphere", 1);
  const SynthCandidate x = SynthesizeGrasp(b.synth, b.object, seed);
  const SynthCandidate y = SynthesizeGrasp(b.synth, b.object, seed);
  EXPECT_EQ(x.q, y.q);
  EXPECT_EQ(x.kept, y.kept);
  EXPECT_NE(AttemptSeed(3, "gripper3", "sphere", 1), AttemptSeed(3, "gripper3", "sphere", 2));
  EXPECT_NE(AttemptSeed(3, "gripper3", "sphere", 1), AttemptSeed(3, "gripper3", "box", 1));
}

// The nearest any hand point is to the object's surface (negative: inside).
double Clearance(const Bundled& b, const Eigen::VectorXd& q) {
  const PointCloud hand = HandCloudInWorld(b.synth.cloud(), LinkTransforms(b.hand, q));
  double least = 1e9;
  for (int i = 0; i < hand.Size(); ++i) least = std::min(least, b.object.sim.distance->Signed(hand.points.row(i).transpose()));
  return least;
}

// RefineGrasp is the energy's local solve: a hand facing the object from 3 cm out (as a synthesis
// attempt starts) ends on its surface without entering it; a kept grasp stays on it.
TEST(Synthesis, RefiningAPoseBringsTheHandOntoTheObjectWithoutEnteringIt) {
  const Bundled b("gripper2", "box");
  const double max_penetration = SynthOptions().max_penetration;
  for (const Eigen::Vector3d& side : {Eigen::Vector3d(1, 0.2, 0.1), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -1, 0)}) {
    const Eigen::Vector3d viewpoint = b.object.centre + side.normalized();
    Eigen::VectorXd start = b.synth.solver().FacingPose(*b.object.sim.distance, b.object.centre, viewpoint, 0.3);
    Eigen::Vector3d entry;
    b.object.sim.distance->Closest(viewpoint, &entry, nullptr);
    start.segment<3>(kPoseTranslation) += 0.03 * (entry - b.object.centre).normalized();
    // Measured: the starts are 8 mm off, 5 mm inside (the open jaws reach around the box) and
    // 6 mm off; they end 0 to 1.1 mm inside.
    EXPECT_GT(std::abs(Clearance(b, start)), 0.003) << "the start already touches";
    const Eigen::VectorXd refined = RefineGrasp(b.synth, b.object, start);
    EXPECT_LT(Clearance(b, refined), 0.002) << side.transpose();
    EXPECT_GT(Clearance(b, refined), -max_penetration) << side.transpose();
  }
  SynthCandidate c;
  for (int attempt = 0; attempt < 8 && !c.kept; ++attempt) {
    c = SynthesizeGrasp(b.synth, b.object, AttemptSeed(0, "gripper2", "box", attempt));
  }
  ASSERT_TRUE(c.kept);
  const Eigen::VectorXd again = RefineGrasp(b.synth, b.object, c.q);
  EXPECT_LT(Clearance(b, again), 0.002);
  EXPECT_GT(Clearance(b, again), -max_penetration);
  Eigen::VectorXd bad = c.q;
  bad[0] = std::nan("");
  EXPECT_THROW(RefineGrasp(b.synth, b.object, bad), Error);
}

TEST(Synthesis, AHandWithoutPalmCentreIsRefused) {
  HandModel hand = LoadHand("gripper2", std::nullopt);
  KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  keypoints.palm_center.reset();
  EXPECT_THROW(SynthHand(hand, keypoints), Error);
}

}  // namespace
}  // namespace geomatch
