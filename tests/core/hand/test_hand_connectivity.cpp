// The meshes placed by FK at the rest pose are connected where the URDF joins their links:
// catches wrong mesh frames (e.g. an up-axis mix-up) and wrong joint origins.
#include <gtest/gtest.h>

#include "core/geometry/kd_tree.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

PointCloud LinkSurface(const HandModel& hand, const std::vector<Eigen::Isometry3d>& T, int link) {
  TriMesh mesh;
  for (const Visual& v : hand.links()[link].visuals) {
    Append(mesh, Transformed(v.mesh, T[link] * v.T_link_visual));
  }
  return SampleSurface(mesh, 4000, 7).cloud;
}

// Distance from a link-frame point to the bounding box of the link's geometry (0 inside).
double DistanceToLinkBox(const HandModel& hand, int link, const Eigen::Vector3d& p_link) {
  Eigen::AlignedBox3d box;
  for (const Visual& v : hand.links()[link].visuals) box.extend(Bounds(Transformed(v.mesh, v.T_link_visual)));
  return box.exteriorDistance(p_link);
}

// For each joint, how far apart its two links are: the surface gap between the child and its
// nearest ancestor with geometry, or 0 when the joint's origin lies in both links' bounding
// boxes (small links such as the shadowhand's 1 mm thumb-base box sit inside their neighbours,
// far from the neighbour's surface but attached all the same).
std::vector<std::pair<std::string, double>> JointGaps(const HandModel& hand) {
  const auto T = LinkTransforms(hand, RestPose(hand));
  std::vector<std::pair<std::string, double>> gaps;
  for (const Joint& joint : hand.joints()) {
    if (hand.links()[joint.child_link].visuals.empty()) continue;
    int ancestor = joint.parent_link;
    while (ancestor > 0 && hand.links()[ancestor].visuals.empty()) {
      ancestor = hand.joints()[hand.links()[ancestor].parent_joint].parent_link;
    }
    if (hand.links()[ancestor].visuals.empty()) continue;
    const Eigen::Vector3d origin_world = T[joint.child_link].translation();
    if (DistanceToLinkBox(hand, joint.child_link, Eigen::Vector3d::Zero()) < 0.002 &&
        DistanceToLinkBox(hand, ancestor, T[ancestor].inverse() * origin_world) < 0.002) {
      gaps.emplace_back(joint.name, 0.0);
      continue;
    }
    const PointCloud child = LinkSurface(hand, T, joint.child_link);
    const KdTree tree(LinkSurface(hand, T, ancestor).points);
    double best = 1e9;
    for (int i = 0; i < child.Size(); ++i) {
      double d2 = 0;
      tree.NearestOne(child.points.row(i).transpose(), &d2);
      best = std::min(best, std::sqrt(d2));
    }
    gaps.emplace_back(joint.name, best);
  }
  return gaps;
}

TEST(HandConnectivity, BuiltinHandsAreConnected) {
  for (const char* name : {"gripper2", "gripper3"}) {
    const HandModel hand = LoadHand(name, std::nullopt);
    for (const auto& [joint, gap] : JointGaps(hand)) EXPECT_LT(gap, 0.003) << name << " " << joint;
  }
}

TEST(HandConnectivity, DataHandsAreConnectedAtRest) {
  GEOMATCH_REQUIRE_DATA(data);
  for (const auto& info : testing::kDataHands) {
    const HandModel hand = LoadHand(info.name, data);
    const auto gaps = JointGaps(hand);
    EXPECT_FALSE(gaps.empty()) << info.name;
    for (const auto& [joint, gap] : gaps) {
      std::printf("%-16s %-40s gap %.4f m\n", info.name, joint.c_str(), gap);
      EXPECT_LT(gap, 0.005) << info.name << " joint " << joint << " child floats " << gap << " m away";
    }
  }
}

// Without the profile's Y-up correction the shadowhand's OBJ meshes point the wrong way and the
// fingers come apart: the check above must see that.
TEST(HandConnectivity, ShadowhandMeshesNeedTheirUpAxisCorrection) {
  GEOMATCH_REQUIRE_DATA(data);
  HandSource source = ResolveHand("shadowhand", data);
  ASSERT_EQ(source.profile.obj_up_axis, "y");
  source.profile.obj_up_axis = "z";
  const HandModel wrong = HandModel::Load(source.urdf, source.name, source.profile, source.mesh_roots);
  int apart = 0;
  for (const auto& [joint, gap] : JointGaps(wrong)) apart += gap > 0.005;
  EXPECT_GE(apart, 5);
}

}  // namespace
}  // namespace geomatch
