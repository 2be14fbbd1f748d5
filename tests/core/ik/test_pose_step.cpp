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

}  // namespace
}  // namespace geomatch
