// The pose step that GeoMatch's predictions and the random-contacts baseline share: IK for each
// chain, then the pose that touches best.
#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/ik/pose_step.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

struct Scene {
  HandModel hand = LoadHand("gripper3", std::nullopt);
  KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  TriMesh mesh = LoadMesh(ResolveObject("sphere", std::nullopt));
  SurfaceDistance surface{mesh};
  IkOptions Options() const {
    IkOptions o;
    o.penetration = true;
    o.restarts = 1;  // one start per approach: the choice is under test, not the solver
    return o;
  }
};

// Six contacts spread round the sphere's equator (a chain a gripper can wrap), or all six
// bunched at one point of it (one it cannot).
ContactChain Chain(const Scene& s, bool spread) {
  ContactChain c;
  const double r = Bounds(s.mesh).sizes().maxCoeff() / 2;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const double a = spread ? 2 * M_PI * i / kNumKeypoints : 0.01 * i;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    c.contacts.row(i) = (Bounds(s.mesh).center() + r * n).transpose();
    c.normals.row(i) = n.transpose();
  }
  return c;
}

TEST(PoseStep, KeepsThePoseThatTouchesBestAndSaysWhichChainItCameFrom) {
  const Scene s;
  const IkSolver solver(s.hand, s.keypoints, s.Options());
  const TouchMeter touch(s.hand, s.surface);
  const PoseStepObject object{&s.surface, Bounds(s.mesh).center()};
  const std::vector<ContactChain> chains = {Chain(s, false), Chain(s, true)};
  const ChosenPose chosen = SolveAndChoose(solver, &touch, chains, object, /*each_approach=*/true);
  ASSERT_LT(chosen.chain, chains.size());
  EXPECT_GT(chosen.ik_seconds, 0);
  EXPECT_EQ(chosen.ik.q.size(), PoseSize(s.hand));
  // The recorded touch is the chosen pose's, and no chain's own poses touch better.
  const GraspTouch measured = touch.Measure(chosen.ik.q);
  EXPECT_EQ(measured.points, chosen.touch.points);
  EXPECT_EQ(measured.surround, chosen.touch.surround);
  for (size_t c = 0; c < chains.size(); ++c) {
    const ChosenPose alone = SolveAndChoose(solver, &touch, {chains[c]}, object, true);
    EXPECT_FALSE(TouchesBetter(alone.touch, chosen.touch)) << "chain " << c << " alone touches better";
  }
}

TEST(PoseStep, WithoutATouchMeterTheFirstChainsLowestCostPoseIsKept) {
  const Scene s;
  const IkSolver solver(s.hand, s.keypoints, s.Options());
  const PoseStepObject object{&s.surface, Bounds(s.mesh).center()};
  const ContactChain first = Chain(s, true);
  const ChosenPose chosen = SolveAndChoose(solver, nullptr, {first}, object, /*each_approach=*/false);
  EXPECT_EQ(chosen.chain, 0u);
  IkProblem problem = ContactProblem(first.contacts, first.normals);
  problem.object_centre = object.centre;
  problem.object_surface = object.surface;
  EXPECT_TRUE(chosen.ik.q.isApprox(solver.Solve(problem).q, 1e-12));  // deterministic, same problem
  EXPECT_THROW(SolveAndChoose(solver, nullptr, {}, object, false), Error);
}

TEST(PoseStep, GraspsOnSeveralThreadsGetTheSamePosesInTheirOrder) {
  const Scene s;
  const IkSolver solver(s.hand, s.keypoints, s.Options());
  const TouchMeter touch(s.hand, s.surface);
  const SdfGrid grid(s.mesh, s.surface, 0.003, kPenetrationGridMargin);  // one lazy grid shared by the threads
  const PoseStepObject object{&s.surface, Bounds(s.mesh).center(), &grid};
  const std::vector<std::vector<ContactChain>> grasps = {
      {Chain(s, true)}, {Chain(s, false), Chain(s, true)}, {Chain(s, false)}, {Chain(s, true), Chain(s, false)}};
  const std::vector<ChosenPose> one = SolveAndChooseEach(solver, &touch, grasps, object, true, 1);
  const std::vector<ChosenPose> three = SolveAndChooseEach(solver, &touch, grasps, object, true, 3);
  ASSERT_EQ(one.size(), grasps.size());
  ASSERT_EQ(three.size(), grasps.size());
  for (size_t g = 0; g < grasps.size(); ++g) {
    EXPECT_EQ(one[g].chain, three[g].chain) << g;
    EXPECT_EQ(one[g].ik.q, three[g].ik.q) << g;  // bit for bit
    const ChosenPose alone = SolveAndChoose(solver, &touch, grasps[g], object, true);
    EXPECT_EQ(alone.ik.q, one[g].ik.q) << g;
  }
  // A grasp without chains fails the whole step, after the others ran, with the pose step's error.
  std::vector<std::vector<ContactChain>> bad = grasps;
  bad[2].clear();
  EXPECT_THROW(SolveAndChooseEach(solver, &touch, bad, object, true, 2), Error);
  EXPECT_THROW(SolveAndChooseEach(solver, &touch, grasps, object, true, 0), Error);
  EXPECT_TRUE(SolveAndChooseEach(solver, &touch, {}, object, true, 2).empty());
}

// The best of the first k chains for several k from one solve: each is SolveAndChoose on those
// chains alone, its time counts only their solves, and bad counts are refused.
TEST(PoseStep, TheBestOfTheFirstKChainsIsWhatThoseChainsAloneGive) {
  const Scene s;
  const IkSolver solver(s.hand, s.keypoints, s.Options());
  const TouchMeter touch(s.hand, s.surface);
  const PoseStepObject object{&s.surface, Bounds(s.mesh).center()};
  const std::vector<ContactChain> chains = {Chain(s, false), Chain(s, false), Chain(s, true)};
  const std::vector<size_t> tries = {1, 2, 3};
  const std::vector<ChosenPose> first = SolveAndChooseFirst(solver, &touch, chains, object, true, tries);
  ASSERT_EQ(first.size(), tries.size());
  for (size_t i = 0; i < tries.size(); ++i) {
    const std::vector<ContactChain> prefix(chains.begin(), chains.begin() + static_cast<long>(tries[i]));
    const ChosenPose alone = SolveAndChoose(solver, &touch, prefix, object, true);
    EXPECT_EQ(first[i].chain, alone.chain) << "k " << tries[i];
    EXPECT_EQ(first[i].ik.q, alone.ik.q) << "k " << tries[i];
    EXPECT_EQ(first[i].touch.surround, alone.touch.surround) << "k " << tries[i];
    if (i > 0) {
      EXPECT_GT(first[i].ik_seconds, first[i - 1].ik_seconds);
    }
  }
  // Chains 0 and 1 are the same, so k = 2 keeps the first (ties are not better); the spread
  // chain, the one a gripper can wrap, is the third, so only k = 3 reaches it.
  EXPECT_EQ(first[1].chain, 0u);
  EXPECT_EQ(first[2].chain, 2u);
  EXPECT_THROW(SolveAndChooseFirst(solver, &touch, chains, object, true, {0}), Error);
  EXPECT_THROW(SolveAndChooseFirst(solver, &touch, chains, object, true, {4}), Error);
  EXPECT_THROW(SolveAndChooseFirst(solver, &touch, chains, object, true, {2, 1}), Error);
  EXPECT_THROW(touch.BestOfFirst({first[0].ik.q}, {2}), Error);
  // Per grasp on threads, the same.
  const auto each = SolveAndChooseEachFirst(solver, &touch, {chains, chains}, object, true, tries, 2);
  ASSERT_EQ(each.size(), 2u);
  for (const auto& g : each) {
    ASSERT_EQ(g.size(), tries.size());
    for (size_t i = 0; i < tries.size(); ++i) EXPECT_EQ(g[i].ik.q, first[i].ik.q);
  }
}

}  // namespace
}  // namespace geomatch
