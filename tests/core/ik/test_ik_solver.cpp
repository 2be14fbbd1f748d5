#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

Eigen::Quaterniond RandomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
  return q.normalized();
}

// A random reachable pose: joints uniform within their limits, any base rotation, base within
// 0.2 m of the origin.
Eigen::VectorXd RandomPose(const HandModel& hand, Rng& rng) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  Eigen::VectorXd joints(hand.NumDof());
  for (int d = 0; d < hand.NumDof(); ++d) joints[d] = lo[d] + rng.Uniform() * (hi[d] - lo[d]);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = RandomRotation(rng).toRotationMatrix();
  base.translation() = Eigen::Vector3d(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5) * 0.4;
  return MakePose(hand, base, joints);
}

// The hand's approach axis at rest (base frame): palm centre towards the keypoints' centroid.
Eigen::Vector3d ApproachAxis(const HandModel& hand, const KeypointSet& keypoints) {
  const auto T_rest = LinkTransforms(hand, RestPose(hand));
  const Eigen::Vector3d palm_rest = T_rest[hand.LinkIndex(keypoints.palm_center->link)] * keypoints.palm_center->p_link;
  return (KeypointPositions(hand, keypoints, T_rest).colwise().mean().transpose() - palm_rest).normalized();
}

struct RoundTrip {
  int solved = 0;
  int trials = 0;
  double worst_bound_violation = 0;
};

// FK keypoints of random poses as targets; the object centre sits 5 cm beyond the keypoints
// along the true approach direction, as a real object would in front of the palm.
RoundTrip RunRoundTrip(const HandModel& hand, const KeypointSet& keypoints, int trials, uint64_t seed) {
  IkSolver solver(hand, keypoints);
  Rng rng(seed);
  RoundTrip out;
  const Eigen::Vector3d approach_hand = ApproachAxis(hand, keypoints);
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  for (int k = 0; k < trials; ++k) {
    const Eigen::VectorXd q_true = RandomPose(hand, rng);
    IkProblem problem;
    problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, q_true));
    problem.object_centre = Eigen::Vector3d(problem.targets.colwise().mean().transpose() +
                                            0.05 * (BaseTransform(q_true).linear() * approach_hand));
    const IkResult r = solver.Solve(problem);
    ++out.trials;
    if (r.max_error < 0.002) ++out.solved;
    const Eigen::VectorXd joints = r.q.tail(hand.NumDof());
    const double v = std::max({(lo - joints).maxCoeff(), (joints - hi).maxCoeff(),
                               r.q.segment<3>(kPoseTranslation).cwiseAbs().maxCoeff() - 0.5, 0.0});
    out.worst_bound_violation = std::max(out.worst_bound_violation, v);
    // The reported error is the real one at the returned q.
    const auto reached = KeypointPositions(hand, keypoints, LinkTransforms(hand, r.q));
    EXPECT_NEAR((reached - problem.targets).rowwise().norm().maxCoeff(), r.max_error, 1e-9);
  }
  return out;
}

TEST(Ik, RoundTripOnTheBundledGripper) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const RoundTrip rt = RunRoundTrip(hand, keypoints, 60, 7);
  EXPECT_GE(rt.solved, 0.95 * rt.trials) << rt.solved << "/" << rt.trials;
  EXPECT_EQ(rt.worst_bound_violation, 0.0);
}

// Issue 26: one actuated DOF drives the whole linkage; IK solves it through the coupling.
TEST(Ik, RoundTripOnTheMimicHandsWithOneActuatedJoint) {
  for (const char* name : {"fourbar_gripper", "mimic_slider"}) {
    const HandModel hand = LoadHand(name, std::nullopt);
    ASSERT_EQ(hand.NumDof(), 1) << name;
    const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
    const RoundTrip rt = RunRoundTrip(hand, keypoints, 40, 3);
    EXPECT_GE(rt.solved, 0.95 * rt.trials) << name << ": " << rt.solved << "/" << rt.trials;
    EXPECT_EQ(rt.worst_bound_violation, 0.0) << name;
  }
}

TEST(Ik, RoundTripOnTheFiveDataHands) {
  GEOMATCH_REQUIRE_DATA(root);
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, root);
    const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
    const RoundTrip rt = RunRoundTrip(hand, keypoints, 100, 11);
    EXPECT_GE(rt.solved, 0.95 * rt.trials) << info.name << ": " << rt.solved << "/" << rt.trials;
    EXPECT_EQ(rt.worst_bound_violation, 0.0) << info.name;
    std::printf("%-16s round trip %d/%d within 2 mm\n", info.name, rt.solved, rt.trials);
  }
}

// Round trips where the centroid approach says nothing: the object centre is the keypoints'
// centroid (contacts all round it), and only the normal at the palm keypoint's contact shows
// where the palm faces. Returns the trials solved to 2 mm.
int SurroundedRoundTrip(const HandModel& hand, const KeypointSet& keypoints, bool palm_starts, int trials) {
  IkOptions options;
  options.palm_starts = palm_starts;
  IkSolver solver(hand, keypoints, options);
  Rng rng(5);
  const Eigen::Vector3d approach_hand = ApproachAxis(hand, keypoints);
  int solved = 0;
  for (int k = 0; k < trials; ++k) {
    const Eigen::VectorXd q_true = RandomPose(hand, rng);
    IkProblem problem;
    problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, q_true));
    problem.object_centre = Eigen::Vector3d(problem.targets.colwise().mean().transpose());
    Eigen::Matrix<double, kNumKeypoints, 3> normals;
    normals.rowwise() = -(BaseTransform(q_true).linear() * approach_hand).transpose();
    problem.normals = normals;
    if (solver.Solve(problem).max_error < 0.002) ++solved;
  }
  return solved;
}

TEST(Ik, PalmStartsComeInAgainstThePalmContactsNormal) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const IkSolver solver(hand, keypoints);
  const auto T_rest = LinkTransforms(hand, RestPose(hand));
  const Eigen::Vector3d approach_hand = ApproachAxis(hand, keypoints);
  IkProblem problem;
  problem.targets = KeypointPositions(hand, keypoints, T_rest);
  problem.object_centre = Eigen::Vector3d(0.3, 0, 0);
  Eigen::Matrix<double, kNumKeypoints, 3> normals = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  normals.rowwise() = Eigen::RowVector3d(1, 0, 0);
  normals.row(3) = Eigen::RowVector3d(0, 1, 0);  // gripper3's keypoint 3 is on the palm
  problem.normals = normals;
  // The palm start's approach is minus that normal; the plain start's points at the centre.
  const Eigen::Vector3d palm_axis = BaseTransform(solver.InitialPose(problem, 0.4, true)).linear() * approach_hand;
  EXPECT_NEAR(palm_axis.y(), -1.0, 1e-9);
  const Eigen::Vector3d centre_axis = BaseTransform(solver.InitialPose(problem, 0.4)).linear() * approach_hand;
  const Eigen::Vector3d to_centre =
      (*problem.object_centre - problem.targets.colwise().mean().transpose()).normalized();
  EXPECT_NEAR(centre_axis.dot(to_centre), 1.0, 1e-9);
  // Twice the starts when nothing stops the search early; the same without normals.
  problem.targets.col(0).array() += 2.0;
  EXPECT_EQ(solver.Solve(problem).starts, 8);
  problem.normals.reset();
  EXPECT_EQ(solver.Solve(problem).starts, 4);
}

TEST(Ik, EachApproachGivesItsOwnBestStartAndSolveKeepsTheCheaper) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const IkSolver solver(hand, keypoints);
  IkProblem problem;
  problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, RestPose(hand)));
  problem.targets.col(0).array() += 2.0;  // out of reach: no start stops the search early
  problem.object_centre = Eigen::Vector3d(2.3, 0, 0);
  Eigen::Matrix<double, kNumKeypoints, 3> normals = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  normals.rowwise() = Eigen::RowVector3d(0, 0, 1);
  problem.normals = normals;
  const std::vector<IkResult> each = solver.SolveEachApproach(problem);
  ASSERT_EQ(each.size(), 2u);
  const int restarts = IkOptions{}.restarts;
  EXPECT_LT(each[0].best_start, restarts);   // the centroid approach's starts
  EXPECT_GE(each[1].best_start, restarts);   // the palm contact's
  EXPECT_FALSE(each[0].palm_approach);
  EXPECT_TRUE(each[1].palm_approach);
  EXPECT_EQ(each[0].starts, restarts);
  EXPECT_EQ(each[1].starts, restarts);
  // Solve keeps the lowest cost of all eight starts: the same pose as its approach's best.
  const IkResult all = solver.Solve(problem);
  EXPECT_EQ(all.q, each[all.best_start / restarts].q);
  EXPECT_NE(each[0].q, each[1].q);
  // Without normals there is one approach, and it is Solve.
  problem.normals.reset();
  const std::vector<IkResult> one = solver.SolveEachApproach(problem);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].q, solver.Solve(problem).q);
}

TEST(Ik, PalmStartsSolveGraspsThatSurroundTheObjectCentre) {
  // shadowhand, the most redundant hand: measured 40/40 with palm starts, 34/40 without.
  GEOMATCH_REQUIRE_DATA(root);
  const HandModel hand = LoadHand("shadowhand", root);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  const int trials = 40;
  const int with = SurroundedRoundTrip(hand, keypoints, true, trials);
  const int without = SurroundedRoundTrip(hand, keypoints, false, trials);
  std::printf("shadowhand surrounded round trips within 2 mm: %d/%d with palm starts, %d/%d without\n", with,
              trials, without, trials);
  EXPECT_GT(with, without);
  EXPECT_GE(with, 0.95 * trials);
}

TEST(Ik, UnreachableTargetsStayWithinBounds) {
  // Targets 2 m away: the translation bound stops the hand, joints stay within limits.
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  IkSolver solver(hand, keypoints);
  IkProblem problem;
  problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, RestPose(hand)));
  problem.targets.col(0).array() += 2.0;
  const IkResult r = solver.Solve(problem);
  EXPECT_LE(r.q.segment<3>(kPoseTranslation).cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  const Eigen::VectorXd joints = r.q.tail(hand.NumDof());
  EXPECT_TRUE((joints.array() >= hand.LowerLimits().array()).all());
  EXPECT_TRUE((joints.array() <= hand.UpperLimits().array()).all());
  EXPECT_GT(r.max_error, 1.0);
  EXPECT_EQ(r.starts, 4);  // no start was good enough to stop early
}

TEST(Ik, DiagnosticsAreReported) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  IkSolver solver(hand, keypoints);
  IkProblem problem;
  Eigen::VectorXd joints = hand.RestJoints();
  joints.array() += 0.2;
  problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints)));
  const IkResult r = solver.Solve(problem);
  EXPECT_LT(r.max_error, 0.002);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GE(r.starts, 1);
  EXPECT_GT(r.seconds, 0.0);
  EXPECT_FALSE(r.termination.empty());
  EXPECT_EQ(r.q.size(), PoseSize(hand));
}

// Solve throws geomatch::Error, and its message names `needle`.
void ExpectSolveErrorNaming(const IkSolver& solver, const IkProblem& problem, const std::string& needle) {
  EXPECT_THROW(
      {
        try {
          solver.Solve(problem);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}

// IkProblem::start: one solve from the given pose instead of the heuristic starts. From a pose
// that already reaches its targets it stays there; from one a little off it comes back.
TEST(Ik, AGivenStartIsTheOnlyStartAndASolvedOneIsKept) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  IkSolver solver(hand, keypoints);
  Rng rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q_true = RandomPose(hand, rng);
    IkProblem problem;
    problem.targets = KeypointPositions(hand, keypoints, LinkTransforms(hand, q_true));
    problem.start = q_true;
    const IkResult at = solver.Solve(problem);
    EXPECT_EQ(at.starts, 1);
    EXPECT_LT(at.max_error, 1e-6);
    EXPECT_LT((at.q - q_true).cwiseAbs().maxCoeff(), 1e-6);
    Eigen::VectorXd off = q_true;
    off.segment<3>(kPoseTranslation) += Eigen::Vector3d(0.01, -0.01, 0.005);
    off.tail(hand.NumDof()) = (off.tail(hand.NumDof()).array() + 0.05).min(hand.UpperLimits().array());
    problem.start = off;
    const std::vector<IkResult> each = solver.SolveEachApproach(problem);
    ASSERT_EQ(each.size(), 1u);
    EXPECT_EQ(each[0].starts, 1);
    EXPECT_LT(each[0].max_error, 2e-3);
  }
  IkProblem problem;
  problem.targets.setZero();
  problem.start = Eigen::VectorXd::Zero(3);
  ExpectSolveErrorNaming(solver, problem, "start pose");
}

TEST(Ik, BadInputIsRejectedWithAClearError) {
  const HandModel hand = LoadHand("gripper3", std::nullopt);
  KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
  IkSolver solver(hand, keypoints);
  IkProblem problem;
  problem.targets.setZero();
  problem.targets(2, 1) = std::nan("");
  ExpectSolveErrorNaming(solver, problem, "non-finite");
  problem.targets.setZero();
  problem.weights = {1, 1, 1};
  EXPECT_THROW(solver.Solve(problem), Error);
  problem.weights = {1, 1, 1, 1, 1, -1};
  EXPECT_THROW(solver.Solve(problem), Error);

  KeypointSet five = keypoints;
  five.keypoints.pop_back();
  EXPECT_THROW(IkSolver(hand, five), Error);
  KeypointSet no_palm = keypoints;
  no_palm.palm_center.reset();
  EXPECT_THROW(IkSolver(hand, no_palm), Error);
  EXPECT_THROW(LoadHand("no_such_hand", std::nullopt), Error);
}

TEST(Ik, ContactTargetsArePushedOutAlongTheNormal) {
  Eigen::Matrix<double, kNumKeypoints, 3> points = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  Eigen::Matrix<double, kNumKeypoints, 3> normals = Eigen::Matrix<double, kNumKeypoints, 3>::Zero();
  normals.col(2).setConstant(2.0);  // not unit: only the direction counts
  normals.row(5).setZero();         // no normal: left in place
  const auto targets = ContactTargets(points, normals);
  EXPECT_NEAR(targets(0, 2), 0.005, 1e-15);
  EXPECT_NEAR(targets(4, 2), 0.005, 1e-15);
  EXPECT_EQ(targets(5, 2), 0.0);
}

// gripper3 at rest with `object` centred on its palm; the targets are the rest keypoints.
struct BuriedPalm {
  explicit BuriedPalm(const TriMesh& object_at_origin) : hand(LoadHand("gripper3", std::nullopt)) {
    keypoints = LoadKeypoints(*DefaultKeypointFile(hand), hand);
    const auto T_rest = LinkTransforms(hand, RestPose(hand));
    palm = T_rest[hand.LinkIndex(keypoints.palm_center->link)] * keypoints.palm_center->p_link;
    sdf = std::make_unique<SurfaceDistance>(Transformed(object_at_origin, Eigen::Isometry3d(Eigen::Translation3d(palm))));
    problem.targets = KeypointPositions(hand, keypoints, T_rest);
    problem.object_centre = palm;
    problem.object_surface = sdf.get();
  }
  HandModel hand;
  KeypointSet keypoints;
  Eigen::Vector3d palm;
  std::unique_ptr<SurfaceDistance> sdf;
  IkProblem problem;
};

TEST(Ik, PenetrationTermPushesTheHandOutOfTheObject) {
  // Keypoint targets taken from a pose whose palm is buried in a sphere: without the penalty
  // the solver reproduces the buried pose; with it, the hand comes out while the keypoints
  // stay close.
  const BuriedPalm b(MakeSphere(0.03, 24, 48));
  const HandModel& hand = b.hand;
  const KeypointSet& keypoints = b.keypoints;
  const IkProblem& problem = b.problem;
  IkOptions plain;
  IkOptions penalised;
  penalised.penetration = true;
  const IkResult without = IkSolver(hand, keypoints, plain).Solve(problem);
  const IkResult with = IkSolver(hand, keypoints, penalised).Solve(problem);
  EXPECT_LT(without.max_error, 0.002);
  EXPECT_GT(without.max_penetration, 0.01);
  EXPECT_LT(with.max_penetration, 0.5 * without.max_penetration)
      << "with " << with.max_penetration << " without " << without.max_penetration;
}

// The deepest point of a dense hand cloud inside the object at q (independent of the solver's).
double DeepestPoint(const HandModel& hand, const SurfaceDistance& sdf, const Eigen::VectorXd& q) {
  const HandCloud cloud = SampleHandCloud(hand, RestPose(hand), 3000, 77);
  const PointCloud world = HandCloudInWorld(cloud, LinkTransforms(hand, q));
  double deepest = 0;
  for (int i = 0; i < world.Size(); ++i) deepest = std::max(deepest, -sdf.Signed(world.points.row(i).transpose()));
  return deepest;
}

TEST(Ik, DenseDepenetrationClearsWhatTheSparsePenaltyMisses) {
  // Targets inside a box wider than the gripper's keypoints: the sparse penalty leaves links in
  // the box between its points; the dense solve takes the hand out.
  const BuriedPalm buried(MakeBox({0.05, 0.05, 0.05}));
  const HandModel& hand = buried.hand;
  const KeypointSet& keypoints = buried.keypoints;
  const IkProblem& problem = buried.problem;
  const SurfaceDistance& sdf = *buried.sdf;
  IkOptions sparse;
  sparse.penetration = true;
  sparse.depenetrate_points = 0;
  IkOptions dense;
  dense.penetration = true;
  const IkResult a = IkSolver(hand, keypoints, sparse).Solve(problem);
  const IkResult b = IkSolver(hand, keypoints, dense).Solve(problem);
  EXPECT_FALSE(a.depenetrated);
  EXPECT_TRUE(b.depenetrated);
  const double deep_a = DeepestPoint(hand, sdf, a.q), deep_b = DeepestPoint(hand, sdf, b.q);
  EXPECT_LT(deep_b, 0.5 * deep_a) << "dense " << deep_b << " sparse " << deep_a;
  EXPECT_LT(deep_b, 0.006);
}

}  // namespace
}  // namespace geomatch
