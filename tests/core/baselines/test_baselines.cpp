// The Table 1 baselines on a bundled hand and object: approach-and-close ends touching the object
// without entering it and holds in the shake test; random contacts go through IK; both seeded.
#include <cmath>
#include <iostream>
#include <gtest/gtest.h>

#include "core/baselines/baselines.h"
#include "core/common/error.h"
#include "core/data/contact_labels.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/ik/grasp_touch.h"
#include "core/sim/shake.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

struct Fixture {
  explicit Fixture(const std::string& hand_name = "gripper2", const std::string& object = "box",
                   const DataRoot& root = std::nullopt)
      : hand(LoadHand(hand_name, root)),
        keypoints(LoadKeypoints(*DefaultKeypointFile(hand), hand)),
        mesh(LoadMesh(ResolveObject(object, root))) {}
  HandModel hand;
  KeypointSet keypoints;
  TriMesh mesh;
  SurfaceDistance surface{mesh};
  PointCloud cloud = SampleSurface(mesh, 1024, 3).cloud;
  BaselineObject Object() const {
    BaselineObject o;
    o.surface = &surface;
    o.cloud = &cloud;
    o.centre = Bounds(mesh).center();
    return o;
  }
};

double LeastClearance(const HandModel& hand, const SurfaceDistance& surface, const Eigen::VectorXd& q) {
  const HandCloud cloud = SampleHandCloud(hand, RestPose(hand), 400, 1);
  const PointCloud world = HandCloudInWorld(cloud, LinkTransforms(hand, q));
  double least = 1e9;
  for (int i = 0; i < world.Size(); ++i) least = std::min(least, surface.Signed(world.points.row(i).transpose()));
  return least;
}

// Returns how many of `count` approach-and-close grasps hold; each must touch without entering.
int HeldApproachGrasps(const Fixture& f, int count) {
  const auto grasps = BaselineGrasps(BaselineMethod::kApproachAndClose, f.hand, f.keypoints, f.Object(), count, 11);
  EXPECT_EQ(static_cast<int>(grasps.size()), count);
  const SimHand sim_hand = PrepareSimHand(f.hand);
  const SimObject object = MakeSimObject("box", f.mesh);
  int held = 0, touching = 0;
  for (const BaselineGrasp& g : grasps) {
    EXPECT_EQ(g.q.size(), PoseSize(f.hand));
    const double clearance = LeastClearance(f.hand, f.surface, g.q);
    EXPECT_GT(clearance, -0.005);  // the closing step's overshoot, seen by another hand sample
    touching += clearance < 0.003;
    for (int d = 0; d < f.hand.NumDof(); ++d) {
      const Joint& j = f.hand.joints()[f.hand.DofJoint(d)];
      EXPECT_GE(g.q[kPoseJoints + d], j.lower);
      EXPECT_LE(g.q[kPoseJoints + d], j.upper);
    }
    held += RunShakeTest(sim_hand, object, g.q).success;
  }
  // Fingers that close past the object (it was not between them) are a failed grasp, not an
  // error; but the approach must reach the object from some of the sides.
  EXPECT_GE(touching, 1);
  return held;
}

TEST(Baselines, ApproachAndCloseTouchesWithoutEntering) { HeldApproachGrasps(Fixture(), 4); }

TEST(Baselines, ApproachAndCloseHoldsALemonWithTheEzgripper) {
  GEOMATCH_REQUIRE_DATA(root);
  // Measured: 4 of 4 from these seeds; a two-finger gripper closed on a small round fruit.
  EXPECT_GE(HeldApproachGrasps(Fixture("ezgripper", "ycb+lemon", root), 4), 3);
}

TEST(Baselines, RandomContactsGoThroughIkAndAreSeeded) {
  const Fixture f;
  const auto a = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 3, 5);
  const auto b = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 3, 5);
  const auto c = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 3, 6);
  ASSERT_EQ(a.size(), 3u);
  for (size_t g = 0; g < a.size(); ++g) {
    EXPECT_TRUE(a[g].q.isApprox(b[g].q));
    EXPECT_FALSE(a[g].contacts.isApprox(c[g].contacts));
    // The contacts are points of the object's surface.
    for (int i = 0; i < kNumKeypoints; ++i) EXPECT_LT(std::abs(f.surface.Signed(a[g].contacts.row(i).transpose())), 2e-3);
  }
  EXPECT_THROW(BaselineMethodFromName("grasp-it"), Error);
  EXPECT_EQ(BaselineMethodFromName("approach"), BaselineMethod::kApproachAndClose);
  BaselineObject no_cloud = f.Object();
  no_cloud.cloud = nullptr;
  EXPECT_THROW(BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, no_cloud, 1, 0), Error);
}

// True contacts + IK: each keypoint's contact is the cloud point nearest to it at the data set's
// pose (the AR modules' teacher-forcing target), and the pose step reaches the flagged ones.
TEST(Baselines, TrueContactsAreTheNearestCloudPointsAndThePoseStepReachesThem) {
  const Fixture f;
  std::vector<Eigen::VectorXd> poses;
  for (const BaselineGrasp& g : BaselineGrasps(BaselineMethod::kApproachAndClose, f.hand, f.keypoints, f.Object(), 3, 11)) {
    poses.push_back(g.q);
  }
  const auto grasps = TrueContactGrasps(f.hand, f.keypoints, f.Object(), poses);
  ASSERT_EQ(grasps.size(), poses.size());
  int flagged = 0;
  double source_gap = 0, reached_gap = 0;  // summed over the flagged keypoints
  for (size_t g = 0; g < grasps.size(); ++g) {
    const auto at_source = KeypointPositions(f.hand, f.keypoints, LinkTransforms(f.hand, poses[g]));
    const auto reached = KeypointPositions(f.hand, f.keypoints, LinkTransforms(f.hand, grasps[g].q));
    for (int i = 0; i < kNumKeypoints; ++i) {
      int nearest = 0;
      (f.cloud.points.rowwise() - at_source.row(i)).rowwise().squaredNorm().minCoeff(&nearest);
      EXPECT_TRUE(grasps[g].contacts.row(i).isApprox(f.cloud.points.row(nearest))) << "grasp " << g << " keypoint " << i;
      const double gap = (at_source.row(i) - f.cloud.points.row(nearest)).norm();
      if (gap < kContactThreshold) {
        ++flagged;
        source_gap += gap;
        reached_gap += (reached.row(i) - grasps[g].contacts.row(i)).norm();
      }
    }
  }
  ASSERT_GT(flagged, 0) << "no keypoint of the source grasps touched the box: the test shows nothing";
  // The pose step brings the flagged keypoints about as close to their contacts as the source
  // grasp had them (its targets sit 5 mm out along the normals, and the hand stays outside).
  std::cout << "mean gap of " << flagged << " flagged keypoints: source " << source_gap / flagged << " m, reached "
            << reached_gap / flagged << " m\n";
  EXPECT_LT(reached_gap / flagged, source_gap / flagged + 0.01);
  const auto again = TrueContactGrasps(f.hand, f.keypoints, f.Object(), poses);
  for (size_t g = 0; g < grasps.size(); ++g) EXPECT_TRUE(again[g].q.isApprox(grasps[g].q));
  Eigen::VectorXd bad = poses[0];
  bad[9] = std::nan("");
  EXPECT_THROW(TrueContactGrasps(f.hand, f.keypoints, f.Object(), {bad}), Error);
  EXPECT_THROW(TrueContactGrasps(f.hand, f.keypoints, f.Object(), {Eigen::VectorXd::Zero(3)}), Error);
}

// Choosing among tries keeps the best-touching one, and the first try is the single-try grasp.
TEST(Baselines, CandidatesKeepTheBestTouchingTry) {
  const Fixture f;
  const HandCloud cloud = SampleHandCloud(f.hand, RestPose(f.hand), kHandCloudSize, kHandCloudSeed);
  const int count = 4, tries = 4;
  const auto single = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), count, 5);
  const auto best = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), count, 5, tries);
  ASSERT_EQ(best.size(), single.size());
  int moved = 0;
  for (int g = 0; g < count; ++g) {
    EXPECT_GE(best[g].candidate, 0);
    EXPECT_LT(best[g].candidate, tries);
    const GraspTouch first = MeasureTouch(f.hand, cloud, f.surface, single[g].q);
    const GraspTouch kept = MeasureTouch(f.hand, cloud, f.surface, best[g].q);
    EXPECT_FALSE(TouchesBetter(first, kept)) << "grasp " << g << " kept a try that touches worse than its first";
    if (best[g].candidate == 0) {
      EXPECT_TRUE(best[g].q.isApprox(single[g].q));
    }
    moved += best[g].candidate != 0;
  }
  EXPECT_GT(moved, 0) << "every first try was kept: the test shows nothing";
  EXPECT_THROW(BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 1, 0, 0), Error);
}

// --tries: one result per try count k, each the grasp --candidates k makes (bit for bit), from
// one run of the largest k; both methods.
TEST(Baselines, TriesGiveTheBestOfEachFirstKAsCandidatesKWould) {
  const Fixture f;
  const std::vector<size_t> tries = {1, 2, 4};
  for (BaselineMethod method : {BaselineMethod::kRandomContacts, BaselineMethod::kApproachAndClose}) {
    const int count = 3;
    const auto curve = BaselineGrasps(method, f.hand, f.keypoints, f.Object(), count, 5, 4, true, tries);
    ASSERT_EQ(curve.size(), count * tries.size());
    int improved = 0;
    for (size_t i = 0; i < tries.size(); ++i) {
      const auto alone = BaselineGrasps(method, f.hand, f.keypoints, f.Object(), count, 5, static_cast<int>(tries[i]));
      for (int g = 0; g < count; ++g) {
        const BaselineGrasp& b = curve[g * tries.size() + i];
        EXPECT_EQ(b.tries, static_cast<int>(tries[i]));
        EXPECT_EQ(b.candidate, alone[g].candidate) << BaselineMethodName(method) << " grasp " << g << " k " << tries[i];
        EXPECT_EQ(b.q, alone[g].q) << BaselineMethodName(method) << " grasp " << g << " k " << tries[i];
        if (i > 0) improved += b.candidate != curve[g * tries.size() + i - 1].candidate;
      }
    }
    EXPECT_GT(improved, 0) << BaselineMethodName(method) << ": more tries never changed a grasp; the test shows nothing";
  }
  EXPECT_THROW(BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 1, 0, 2, true, {1, 4}),
               Error);
  EXPECT_THROW(BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), 1, 0, 4, true, {2, 1}),
               Error);
}

// Choosing the IK approach by touch: the same contacts, and a pose that touches no worse than the
// lowest-cost one (which is one of the approaches' poses).
TEST(Baselines, ApproachByTouchKeepsTheBetterTouchingApproach) {
  const Fixture f;
  const HandCloud cloud = SampleHandCloud(f.hand, RestPose(f.hand), kHandCloudSize, kHandCloudSeed);
  const int count = 6;
  const auto by_cost =
      BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), count, 5, 1, false);
  const auto by_touch = BaselineGrasps(BaselineMethod::kRandomContacts, f.hand, f.keypoints, f.Object(), count, 5);
  ASSERT_EQ(by_touch.size(), by_cost.size());
  int changed = 0;
  for (int g = 0; g < count; ++g) {
    EXPECT_EQ(by_touch[g].contacts, by_cost[g].contacts);
    const GraspTouch cost_touch = MeasureTouch(f.hand, cloud, f.surface, by_cost[g].q);
    const GraspTouch kept = MeasureTouch(f.hand, cloud, f.surface, by_touch[g].q);
    EXPECT_FALSE(TouchesBetter(cost_touch, kept)) << "grasp " << g;
    changed += !by_touch[g].q.isApprox(by_cost[g].q);
  }
  EXPECT_GT(changed, 0) << "the touch choice kept every lowest-cost pose: the test shows nothing";
}

// The touch measure: nothing away from the object; a closed grasp touches it from opposite sides;
// a hand inside it is rejected before any count.
TEST(GraspTouch, CountsTouchingPointsAndTheSidesTheyStop) {
  const Fixture f;
  const HandCloud cloud = SampleHandCloud(f.hand, RestPose(f.hand), kHandCloudSize, kHandCloudSeed);
  Eigen::VectorXd away = RestPose(f.hand);
  away.head<3>() += Eigen::Vector3d(1.0, 0, 0);
  const GraspTouch none = MeasureTouch(f.hand, cloud, f.surface, away);
  EXPECT_EQ(none.points, 0);
  EXPECT_EQ(none.directions, 0);
  EXPECT_EQ(none.max_penetration, 0);
  EXPECT_EQ(none.surround, -1);
  // Approach-and-close grasps end touching: the best of them is held from at least two sides.
  GraspTouch closed;
  for (const BaselineGrasp& g : BaselineGrasps(BaselineMethod::kApproachAndClose, f.hand, f.keypoints, f.Object(), 4, 11)) {
    const GraspTouch t = MeasureTouch(f.hand, cloud, f.surface, g.q);
    EXPECT_LE(t.max_penetration, 0.006);
    if (TouchesBetter(t, closed)) closed = t;
  }
  EXPECT_GT(closed.points, 0);
  EXPECT_GE(closed.directions, 2);
  EXPECT_LE(closed.directions, 6);
  EXPECT_GT(closed.surround, -1);
  EXPECT_LE(closed.surround, 1);
  // The hand's origin at the box's centre: deep inside, worse than not touching at all.
  Eigen::VectorXd inside = RestPose(f.hand);
  inside.head<3>() = Bounds(f.mesh).center();
  const GraspTouch deep = MeasureTouch(f.hand, cloud, f.surface, inside);
  EXPECT_GT(deep.max_penetration, kTouchMaxPenetration);
  EXPECT_TRUE(TouchesBetter(none, deep));
  // Order: penetration limit first, then surround, then directions, then points; ties are not
  // better.
  const GraspTouch a{10, 6, 0.002, 0.3}, b{50, 5, 0.0, 0.3}, c{20, 6, 0.002, 0.3}, d{99, 6, 0.02, 0.9},
      e{5, 4, 0.004, 0.5};
  EXPECT_TRUE(TouchesBetter(a, b));
  EXPECT_TRUE(TouchesBetter(c, a));
  EXPECT_TRUE(TouchesBetter(b, d));
  EXPECT_TRUE(TouchesBetter(e, c));
  EXPECT_FALSE(TouchesBetter(a, a));
}

// Surround: how far round the object the touching normals reach, as the worst push direction.
TEST(GraspTouch, SurroundIsTheWorstDirectionsBestNormal) {
  using V = Eigen::Vector3d;
  EXPECT_EQ(SurroundScore({}), -1);
  // One normal: the opposite direction meets it head-on.
  EXPECT_NEAR(SurroundScore({V::UnitZ()}), -1, 0.01);
  // The six axes: the worst directions are the cube's corners, 1/sqrt(3) from three of them.
  const std::vector<V> axes{V::UnitX(), -V::UnitX(), V::UnitY(), -V::UnitY(), V::UnitZ(), -V::UnitZ()};
  EXPECT_GE(SurroundScore(axes), 1 / std::sqrt(3.0) - 1e-9);
  EXPECT_LT(SurroundScore(axes), 0.62);
  // Without -z: the directions near -z meet only the sideways normals, nearly square on.
  const std::vector<V> open_below(axes.begin(), axes.end() - 1);
  EXPECT_LT(SurroundScore(open_below), 0.1);
  EXPECT_GT(SurroundScore(open_below), -0.01);
  // Fingers on one side only (normals within 30 degrees of +x): pushed towards -x, nothing stops it.
  std::vector<V> one_side;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    one_side.push_back(V(std::cos(M_PI / 6), std::sin(M_PI / 6) * std::cos(a), std::sin(M_PI / 6) * std::sin(a)));
  }
  EXPECT_LT(SurroundScore(one_side), -0.8);
}

}  // namespace
}  // namespace geomatch
