// SynthHand (the contact groups, their candidates and the self-collision pairs of a hand, from its
// collision matrix) and
// SynthObject: what synthesis and refinement prepare once per hand and per object.
#include <algorithm>

#include "core/common/error.h"
#include "core/hand/kinematics.h"
#include "core/synth/finger_groups.h"
#include "core/synth/grasp_synth.h"

namespace geomatch {

using synth_detail::FindFingers;
using synth_detail::IsDescendant;

namespace {
constexpr int kKeypointCloudSize = 20000;
}  // namespace

SynthHand::SynthHand(const HandModel& hand, const KeypointSet& keypoints,
                     const SynthOptions& options, std::optional<CollisionMatrix> matrix)
    : hand_(hand), keypoints_(keypoints), solver_(std::make_unique<IkSolver>(hand, keypoints)) {
  sim_ = PrepareSimHand(hand);
  self_spheres_ = MakeSelfCollisionSpheres(hand);
  matrix_ = matrix ? std::move(*matrix) : HandCollisionMatrix(hand);
  num_links_ = static_cast<int>(hand.links().size());
  const int palm = hand.LinkIndex(keypoints.palm_center->link);
  std::vector<int> finger, depth;
  int fingers = FindFingers(hand, palm, &finger, &depth);
  if (fingers < 2) fingers = FindFingers(hand, 0, &finger, &depth);  // fingers hang off a link above the palm
  if (fingers < 1) throw Error("hand '" + hand.name() + "' has no movable finger to grasp with");
  // Inward-facing finger surface: the normal points towards the keypoints' centroid at rest.
  const auto T = LinkTransforms(hand, RestPose(hand));
  const auto at_rest = KeypointPositions(hand, keypoints, T);
  const Eigen::Vector3d centre = at_rest.colwise().mean().transpose();
  // The palm (its link and what is fixed to it) is one more contact group: power grasps press
  // the object into it.
  fingers_.assign(fingers + 1, {});
  const auto group_of = [&](int l) {
    if (finger[l] >= 0) return finger[l];
    return l == palm || IsDescendant(hand, l, palm) ? fingers : -1;
  };
  std::vector<int> keypoint_group;
  for (const LinkPoint& k : keypoints.keypoints) keypoint_group.push_back(group_of(hand.LinkIndex(k.link)));
  const double radius = options.keypoint_radius;
  // Near keypoints, a denser cloud: the 1000-point one has few points on a fingertip.
  const HandCloud dense =
      radius > 0 ? SampleHandCloud(hand, RestPose(hand), kKeypointCloudSize, kHandCloudSeed) : HandCloud{};
  const HandCloud& source = radius > 0 ? dense : sim_.cloud;
  for (int i = 0; i < source.Size(); ++i) {
    const int l = source.link[i];
    const int g = group_of(l);
    if (g < 0) continue;
    const Eigen::Vector3d p = T[l] * source.p_link.row(i).transpose();
    const Eigen::Vector3d n = T[l].linear() * source.n_link.row(i).transpose();
    const Eigen::Vector3d to_centre = centre - p;
    if (n.dot(to_centre) <= 0.3 * to_centre.norm()) continue;
    if (radius > 0) {
      bool near = false;
      for (int k = 0; k < at_rest.rows(); ++k) {
        near = near || (keypoint_group[k] == g && (at_rest.row(k).transpose() - p).norm() <= radius);
      }
      if (!near) continue;
    }
    fingers_[g].push_back({l, source.p_link.row(i).transpose(), source.n_link.row(i).transpose()});
  }
  fingers_.erase(std::remove_if(fingers_.begin(), fingers_.end(), [](const auto& f) { return f.size() < 3; }),
                 fingers_.end());
  if (fingers_.empty()) throw Error("hand '" + hand.name() + "' has no inward-facing finger surface to grasp with");
  // Self-collision: the pairs the hand's matrix checks (the one hand-info prints).
  may_collide_.assign(static_cast<size_t>(num_links_) * num_links_, 0);
  for (const CollisionPair& p : matrix_.pairs) {
    if (p.reason == CollisionReason::kChecked)
      may_collide_[p.a * num_links_ + p.b] = may_collide_[p.b * num_links_ + p.a] = 1;
  }
  const auto& spheres = self_spheres_.spheres;
  for (int a = 0; a < static_cast<int>(spheres.size()); ++a) {
    for (int b = a + 1; b < static_cast<int>(spheres.size()); ++b) {
      if (MayCollide(spheres[a].link, spheres[b].link)) sphere_pairs_.emplace_back(a, b);
    }
  }
}

SynthHand::~SynthHand() = default;

SynthObject MakeSynthObject(const std::string& name, TriMesh mesh) {
  SynthObject o;
  o.sim = MakeSimObject(name, std::move(mesh));
  o.sdf = std::make_shared<const SdfGrid>(o.sim.mesh, *o.sim.distance);
  o.centre = 0.5 * (o.sim.mesh.vertices.colwise().minCoeff() + o.sim.mesh.vertices.colwise().maxCoeff()).transpose();
  return o;
}

}  // namespace geomatch
