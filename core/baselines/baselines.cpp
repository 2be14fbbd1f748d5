#include "core/baselines/baselines.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/data/contact_labels.h"
#include "core/formats/contacts_file.h"
#include "core/geometry/kd_tree.h"
#include "core/hand/kinematics.h"
#include "core/ik/grasp_touch.h"
#include "core/ik/ik_solver.h"
#include "core/ik/pose_step.h"

namespace geomatch {

namespace {

constexpr double kTouch = 0.001;       // m: a link this close to the surface touches it
constexpr double kJointStep = 0.02;    // rad (or m for prismatic joints) per closing step
constexpr double kBackoffStep = 0.0025;

uint64_t GraspSeed(uint64_t seed, int g) { return seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(g) * 7919 + 1; }

// The smallest signed distance of the hand cloud points on `links` (all links if empty).
double Clearance(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& surface,
                 const Eigen::VectorXd& q, const std::vector<bool>& links) {
  const auto T = LinkTransforms(hand, q);
  double least = std::numeric_limits<double>::infinity();
  for (int i = 0; i < cloud.Size(); ++i) {
    if (!links.empty() && !links[cloud.link[i]]) continue;
    least = std::min(least, surface.Signed(T[cloud.link[i]] * cloud.p_link.row(i).transpose()));
  }
  return least;
}

double KeypointSpread(const HandModel& hand, const KeypointSet& keypoints, const Eigen::VectorXd& q,
                      const Eigen::Vector3d& centre) {
  const auto p = KeypointPositions(hand, keypoints, LinkTransforms(hand, q));
  return (p.rowwise() - centre.transpose()).rowwise().norm().sum();
}

// Six random surface points, one per keypoint, with their outward normals.
ContactChain RandomChain(const BaselineObject& object, Rng& rng) {
  ContactChain chain;
  for (int i = 0; i < kNumKeypoints; ++i) {
    const int v = rng.UniformInt(object.cloud->Size());
    chain.contacts.row(i) = object.cloud->points.row(v);
    chain.normals.row(i) = object.cloud->normals.row(v);
  }
  return chain;
}

BaselineGrasp ApproachAndClose(const HandModel& hand, const KeypointSet& keypoints, const IkSolver& solver,
                               const HandCloud& cloud, const BaselineObject& object, Rng& rng) {
  const SurfaceDistance& surface = *object.surface;
  // A random side and roll; the palm faces the object there.
  Eigen::Vector3d side(rng.Normal(), rng.Normal(), rng.Normal());
  side.normalize();
  Eigen::VectorXd q = solver.FacingPose(surface, object.centre, object.centre + side, 2 * M_PI * rng.Uniform());
  // Each joint closes the way that brings the keypoints towards the object centre.
  const int dof = hand.NumDof();
  // Joints that hardly change that distance (finger spread, thumb rotation) stay at rest.
  std::vector<double> direction(dof, 0), effect(dof, 0);
  for (int d = 0; d < dof; ++d) {
    const Joint& joint = hand.joints()[hand.DofJoint(d)];
    Eigen::VectorXd plus = q, minus = q;
    plus[kPoseJoints + d] = std::min(joint.upper, q[kPoseJoints + d] + kJointStep);
    minus[kPoseJoints + d] = std::max(joint.lower, q[kPoseJoints + d] - kJointStep);
    const double f_plus = KeypointSpread(hand, keypoints, plus, object.centre);
    const double f_minus = KeypointSpread(hand, keypoints, minus, object.centre);
    direction[d] = f_plus < f_minus ? 1 : -1;
    effect[d] = std::abs(f_plus - f_minus) / std::max(1e-9, plus[kPoseJoints + d] - minus[kPoseJoints + d]);
  }
  const double strongest = dof ? *std::max_element(effect.begin(), effect.end()) : 0;
  for (int d = 0; d < dof; ++d) {
    // Prismatic fingers (parallel jaws) always close; weak revolute joints are spread joints.
    const bool prismatic = hand.joints()[hand.DofJoint(d)].type == JointType::kPrismatic;
    if (!prismatic && effect[d] < 0.2 * strongest) direction[d] = 0;
  }
  // Open the hand (closing joints at their opening limit), then back off along the side until
  // no hand point is inside the object: the palm comes as close as the open fingers allow.
  for (int d = 0; d < dof; ++d) {
    const Joint& joint = hand.joints()[hand.DofJoint(d)];
    if (direction[d] != 0) q[kPoseJoints + d] = direction[d] > 0 ? joint.lower : joint.upper;
  }
  for (int s = 0; s < 200 && Clearance(hand, cloud, surface, q, {}) < 0; ++s) q.head<3>() += kBackoffStep * side;
  // The links each joint moves.
  std::vector<std::vector<bool>> moved(dof);
  const auto T0 = LinkTransforms(hand, q);
  for (int d = 0; d < dof; ++d) {
    Eigen::VectorXd turned = q;
    turned[kPoseJoints + d] += direction[d] * kJointStep;
    const auto T = LinkTransforms(hand, turned);
    moved[d].assign(T.size(), false);
    for (size_t l = 0; l < T.size(); ++l) moved[d][l] = !T[l].isApprox(T0[l], 1e-12);
  }
  // Close: step every joint that is free until its links touch or its limit stops it.
  std::vector<bool> done(dof, false);
  for (int step = 0; step < 400; ++step) {
    bool any = false;
    for (int d = 0; d < dof; ++d) {
      if (done[d] || direction[d] == 0) continue;
      const Joint& joint = hand.joints()[hand.DofJoint(d)];
      Eigen::VectorXd next = q;
      next[kPoseJoints + d] = std::clamp(q[kPoseJoints + d] + direction[d] * kJointStep, joint.lower, joint.upper);
      if (next[kPoseJoints + d] == q[kPoseJoints + d] || Clearance(hand, cloud, surface, q, moved[d]) < kTouch) {
        done[d] = true;
        continue;
      }
      if (Clearance(hand, cloud, surface, next, moved[d]) < -kTouch) {
        done[d] = true;  // the step would push into the object: stop short of it
        continue;
      }
      q = next;
      any = true;
    }
    if (!any) break;
  }
  BaselineGrasp g;
  g.q = q;
  g.contacts = KeypointPositions(hand, keypoints, LinkTransforms(hand, q));
  return g;
}

}  // namespace

BaselineMethod BaselineMethodFromName(const std::string& name) {
  if (name == "random") return BaselineMethod::kRandomContacts;
  if (name == "approach") return BaselineMethod::kApproachAndClose;
  throw Error("unknown baseline '" + name + "' (known: random, approach)");
}

const char* BaselineMethodName(BaselineMethod method) {
  return method == BaselineMethod::kRandomContacts ? "random" : "approach";
}

std::vector<BaselineGrasp> BaselineGrasps(BaselineMethod method, const HandModel& hand, const KeypointSet& keypoints,
                                          const BaselineObject& object, int count, uint64_t seed, int candidates,
                                          bool approach_by_touch, const std::vector<size_t>& tries_wanted) {
  if (!object.surface) throw Error("baseline grasps need the object's surface");
  if (method == BaselineMethod::kRandomContacts && (!object.cloud || !object.cloud->HasNormals() || object.cloud->Size() == 0)) {
    throw Error("random-contact grasps need the object's cloud with normals");
  }
  if (count < 1) throw Error("baseline grasp count must be at least 1");
  if (candidates < 1) throw Error("baseline candidates must be at least 1");
  const std::vector<size_t> tries = tries_wanted.empty() ? std::vector<size_t>{static_cast<size_t>(candidates)} : tries_wanted;
  if (tries.back() > static_cast<size_t>(candidates)) throw Error("baseline tries cannot exceed its candidates");
  IkOptions options;
  options.penetration = true;
  const IkSolver solver(hand, keypoints, options);
  const HandCloud cloud = SampleHandCloud(hand, RestPose(hand), 400, kHandCloudSeed);
  const bool each_approach = approach_by_touch && method == BaselineMethod::kRandomContacts;
  const std::optional<TouchMeter> touch_meter = candidates > 1 || each_approach
                                                    ? std::optional<TouchMeter>(std::in_place, hand, *object.surface)
                                                    : std::nullopt;
  const TouchMeter* touch = touch_meter ? &*touch_meter : nullptr;
  std::vector<BaselineGrasp> out;
  for (int g = 0; g < count; ++g) {
    const auto t0 = std::chrono::steady_clock::now();
    auto rng_of = [&](int c) { return Rng(c == 0 ? GraspSeed(seed, g) : GraspSeed(GraspSeed(seed, g), c)); };
    std::vector<BaselineGrasp> best(tries.size());
    if (method == BaselineMethod::kRandomContacts) {
      // The pose step GeoMatch's predictions go through, with random chains for the AR ones.
      std::vector<ContactChain> chains;
      for (int c = 0; c < candidates; ++c) {
        Rng rng = rng_of(c);
        chains.push_back(RandomChain(object, rng));
      }
      const std::vector<ChosenPose> chosen =
          SolveAndChooseFirst(solver, touch, chains, {object.surface, object.centre, object.grid}, each_approach, tries);
      for (size_t i = 0; i < tries.size(); ++i) {
        best[i].q = chosen[i].ik.q;
        best[i].contacts = chains[chosen[i].chain].contacts;
        best[i].candidate = static_cast<int>(chosen[i].chain);
      }
    } else {
      std::vector<BaselineGrasp> made;
      std::vector<Eigen::VectorXd> poses;
      for (int c = 0; c < static_cast<int>(tries.back()); ++c) {
        Rng rng = rng_of(c);
        made.push_back(ApproachAndClose(hand, keypoints, solver, cloud, object, rng));
        made.back().candidate = c;
        poses.push_back(made.back().q);
      }
      const std::vector<size_t> chosen = touch ? touch->BestOfFirst(poses, tries) : std::vector<size_t>(tries.size(), 0);
      for (size_t i = 0; i < tries.size(); ++i) best[i] = made[chosen[i]];
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (size_t i = 0; i < tries.size(); ++i) {
      best[i].tries = static_cast<int>(tries[i]);
      best[i].seconds = seconds;
      out.push_back(std::move(best[i]));
    }
  }
  return out;
}

std::vector<BaselineGrasp> TrueContactGrasps(const HandModel& hand, const KeypointSet& keypoints,
                                             const BaselineObject& object,
                                             const std::vector<Eigen::VectorXd>& grasp_poses, bool approach_by_touch) {
  if (!object.surface) throw Error("true-contact grasps need the object's surface");
  if (!object.cloud || !object.cloud->HasNormals() || object.cloud->Size() == 0) {
    throw Error("true-contact grasps need the object's cloud with normals");
  }
  IkOptions options;
  options.penetration = true;
  const IkSolver solver(hand, keypoints, options);
  const std::optional<TouchMeter> touch_meter =
      approach_by_touch ? std::optional<TouchMeter>(std::in_place, hand, *object.surface) : std::nullopt;
  const KdTree tree(object.cloud->points);
  std::vector<BaselineGrasp> out;
  for (const Eigen::VectorXd& q : grasp_poses) {
    CheckPose(hand, q);
    const auto t0 = std::chrono::steady_clock::now();
    const ContactLabels labels = ComputeContactLabels(tree, KeypointPositions(hand, keypoints, LinkTransforms(hand, q)));
    ContactChain chain;
    for (int i = 0; i < kNumKeypoints; ++i) {
      chain.contacts.row(i) = object.cloud->points.row(labels.nearest[i]);
      chain.normals.row(i) = object.cloud->normals.row(labels.nearest[i]);
      chain.weights[i] = labels.in_contact[i] ? 1.0 : kNoContactWeight;
    }
    const ChosenPose chosen = SolveAndChooseFirst(solver, touch_meter ? &*touch_meter : nullptr, {chain},
                                                  {object.surface, object.centre, object.grid}, approach_by_touch, {1})
                                  .front();
    BaselineGrasp g;
    g.q = chosen.ik.q;
    g.contacts = chain.contacts;
    g.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace geomatch
