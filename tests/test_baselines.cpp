// The Table 1 baselines on a bundled hand and object: approach-and-close ends touching the object
// without entering it and holds in the shake test; random contacts go through IK; both seeded.
#include <gtest/gtest.h>

#include "core/baselines/baselines.h"
#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake_test.h"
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
  const HandCollision collision = MakeHandCollision(f.hand);
  const HandCloud hand_cloud = SampleHandCloud(f.hand, RestPose(f.hand), kHandCloudSize, kHandCloudSeed);
  const SimObject object = MakeSimObject("box", f.mesh);
  int held = 0, touching = 0;
  for (const BaselineGrasp& g : grasps) {
    EXPECT_EQ(g.q.size(), PoseSize(f.hand));
    const double clearance = LeastClearance(f.hand, f.surface, g.q);
    EXPECT_GT(clearance, -0.005);  // the closing step's overshoot, seen by another hand sample
    touching += clearance < 0.003;
    for (int d = 0; d < f.hand.NumDof(); ++d) {
      const Joint& j = f.hand.joints()[f.hand.DofJoint(d)];
      EXPECT_GE(g.q[9 + d], j.lower);
      EXPECT_LE(g.q[9 + d], j.upper);
    }
    held += RunShakeTest(f.hand, collision, hand_cloud, object, g.q).success;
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

}  // namespace
}  // namespace geomatch
