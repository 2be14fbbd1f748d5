#include "core/eval/shake_batch.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/process_pool.h"
#include "core/common/rng.h"
#include "core/eval/grasp_quality.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/hand_ref.h"
#include "core/hand/kinematics.h"
#include "core/hand/rotation6d.h"
#include "core/sim/convex_decomposition.h"

namespace geomatch {

void LoadGraspAssets(const GraspEntry& g, int index, const std::string& file, bool relative_hands, const DataRoot& root,
                     Engine engine, GraspAssets* assets) {
  try {
    if (!assets->hands.count(g.hand)) {
      auto hand = std::make_unique<HandModel>(LoadHand(relative_hands ? ResolveHandRef(g.hand, file) : g.hand, root));
      assets->sim[g.hand] = PrepareSimHand(*hand);
      assets->hands[g.hand] = std::move(hand);
    }
    const HandModel& hand = *assets->hands[g.hand];
    if (g.q.size() != PoseSize(hand)) {
      throw Error("pose has " + std::to_string(g.q.size()) + " values, hand '" + g.hand + "' needs " +
                  std::to_string(PoseSize(hand)));
    }
    CheckPose(hand, g.q);
    if (!assets->objects.count(g.object)) {
      assets->objects.emplace(g.object, MakeSimObject(g.object, LoadMesh(ResolveObject(g.object, root))));
      // Before the workers fork, so that they share the pieces instead of each making them.
      if (engine == Engine::kMujoco) ObjectPieces(assets->objects.at(g.object));
    }
  } catch (const Error& e) {
    ThrowFileError(file, "grasp " + std::to_string(index) + ": " + e.what());
  }
}

std::string PoseKey(const GraspEntry& g) {
  return g.hand + '\n' + g.object + '\n' +
         std::string(reinterpret_cast<const char*>(g.q.data()), sizeof(double) * g.q.size());
}

GraspOutcome OutcomeOf(const ShakeResult& r, int index, const GraspEntry& g) {
  GraspOutcome o;
  o.index = index;
  o.hand = g.hand;
  o.object = g.object;
  o.method = g.method.value_or("");
  o.success = r.success;
  o.blew_up = r.blew_up;
  o.failure = r.failure;
  o.cause = FailureCauseName(r.cause);
  o.lost_at = r.lost_at;
  o.displacement = r.displacement;
  o.trial_contacts = r.trial_contacts;
  o.initial_penetration = r.initial_penetration;
  o.deepest_point = r.deepest_point;
  o.contacts = r.contacts_after_settle;
  o.settle_displacement = r.settle_displacement;
  o.settle_rotation = r.settle_rotation;
  o.seconds = r.seconds;
  o.q = g.q;
  o.refined_q = r.refined_q;
  return o;
}

TrialSettings DefaultTrials(int count, uint64_t seed) { return {count, 0.005, 5 * M_PI / 180, seed}; }

Eigen::VectorXd PerturbedPose(const Eigen::VectorXd& q, const TrialSettings& s, const std::string& key, int k) {
  Rng rng(HashValue(HashText(key) + ":" + std::to_string(s.seed) + ":" + std::to_string(k)));
  auto unit = [&] {
    for (;;) {  // rejection from the cube: portable, no std:: distribution
      const Eigen::Vector3d v(2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1);
      const double n = v.norm();
      if (n > 1e-6 && n <= 1) return Eigen::Vector3d(v / n);
    }
  };
  // Uniform in the ball: a uniform direction, and a radius with density r^2.
  const Eigen::Vector3d shift = s.translation_m * std::cbrt(rng.Uniform()) * unit();
  const Eigen::AngleAxisd turn(s.rotation_rad * rng.Uniform(), unit());
  Eigen::VectorXd out = q;
  out.segment<3>(kPoseTranslation) += shift;
  const Eigen::Matrix3d R = turn.toRotationMatrix() * RotationFrom6d(q.segment<6>(kPoseRotation));
  out.segment<6>(kPoseRotation) = RotationTo6d(R);
  return out;
}

namespace {

// The settled contacts, merged: within kQualityMergeDistance on one link, one contact at their
// mean point with their mean normal (into the object); at most kQualityMaxContacts, the patches
// of most points first.
std::vector<QualityContact> MergedContacts(const std::vector<FrameContact>& contacts) {
  struct Patch {
    int link;
    Eigen::Vector3d sum_point = Eigen::Vector3d::Zero(), sum_normal = Eigen::Vector3d::Zero(), first;
    int count = 0;
  };
  std::vector<Patch> patches;
  for (const FrameContact& c : contacts) {
    Patch* into = nullptr;
    for (Patch& p : patches) {
      if (p.link == c.link && (p.first - c.point).norm() < kQualityMergeDistance) into = &p;
    }
    if (!into) {
      patches.push_back({c.link, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), c.point, 0});
      into = &patches.back();
    }
    into->sum_point += c.point;
    into->sum_normal -= c.normal;  // the contact normal points at the hand; the push goes into the object
    ++into->count;
  }
  std::stable_sort(patches.begin(), patches.end(), [](const Patch& a, const Patch& b) { return a.count > b.count; });
  std::vector<QualityContact> out;
  for (const Patch& p : patches) {
    if (static_cast<int>(out.size()) == kQualityMaxContacts) break;
    if (p.sum_normal.norm() < 1e-9) continue;
    out.push_back({p.sum_point / p.count, p.sum_normal.normalized()});
  }
  return out;
}

}  // namespace

QualitySettings QualityConventions(const SimOptions& sim) {
  return {kQualityConeEdges, sim.friction, "object radius (farthest vertex from the centre of mass)",
          "union of the cone edges' wrenches (Ferrari-Canny L1)"};
}

void AddQuality(const ShakeResult& r, const SimObject& object, const SimOptions& sim, GraspOutcome* o) {
  const std::vector<QualityContact> contacts = MergedContacts(r.settled_contacts);
  QualityOptions q;
  q.friction = sim.friction;
  q.cone_edges = kQualityConeEdges;
  q.torque_scale = std::max(object.radius, 1e-3);
  q.centre = r.settled_object * object.centre_of_mass;
  const GraspQuality g = ComputeGraspQuality(contacts, q);
  o->epsilon = g.epsilon;
  o->volume = g.volume;
  o->quality_contacts = g.contacts;
}

GraspOutcome TestGrasp(const SimHand& hand, const SimObject& object, const GraspEntry& g, int index,
                       const BatchOptions& options) {
  const ShakeResult result = RunShakeTest(hand, object, g.q, options.sim);
  GraspOutcome o = OutcomeOf(result, index, g);
  if (options.quality) AddQuality(result, object, options.sim, &o);
  if (options.trials.count > 0) {
    const std::string key = PoseKey(g);
    o.trials_count = options.trials.count;
    for (int k = 0; k < options.trials.count; ++k) {
      o.trials_held += RunShakeTest(hand, object, PerturbedPose(g.q, options.trials, key, k), options.sim).success;
    }
  }
  return o;
}

namespace {

GraspOutcome Failed(const GraspEntry& g, int index, const std::string& why, bool blew_up) {
  GraspOutcome o;
  o.index = index;
  o.hand = g.hand;
  o.object = g.object;
  o.method = g.method.value_or("");
  o.blew_up = blew_up;
  o.failure = why;
  o.cause = blew_up ? "blow-up" : "error";
  o.q = g.q;
  return o;
}

// Each distinct grasp of `indices` over the workers; outcomes by grasp index.
std::map<int, GraspOutcome> RunDistinctGrasps(const GraspAssets& assets, const std::vector<GraspEntry>& grasps,
                                              const std::vector<int>& distinct, const BatchOptions& options) {
  std::map<int, GraspOutcome> out;
  if (distinct.empty()) return out;
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(distinct.size())));
  ProcessPool pool(jobs, [&](const std::string& task) {
    const int i = std::stoi(task);
    try {
      return ToJson(TestGrasp(assets.sim.at(grasps[i].hand), assets.objects.at(grasps[i].object), grasps[i], i, options))
          .dump();
    } catch (const std::exception& e) {
      return ToJson(Failed(grasps[i], i, std::string("evaluation error: ") + e.what(), false)).dump();
    }
  });
  for (int i : distinct) pool.Submit(std::to_string(i));
  int held = 0;
  while (auto r = pool.Next()) {
    const int i = std::stoi(r->task);
    // A worker that died (a crash inside the physics engine) fails its grasp, loudly.
    GraspOutcome o = r->lost ? Failed(grasps[i], i, "worker process died (" + r->result + ")", true)
                             : OutcomeFromJson(nlohmann::json::parse(r->result));
    held += o.success;
    out.emplace(i, std::move(o));
    if (options.progress) options.progress(static_cast<int>(out.size()), held);
  }
  return out;
}

}  // namespace

std::vector<GraspOutcome> RunShakeBatch(const GraspAssets& assets, const std::vector<GraspEntry>& grasps,
                                        const std::vector<int>& indices, const BatchOptions& options) {
  // A batch of best-of-k grasps (predict/baseline --tries) repeats a pose wherever more tries
  // found nothing better: each distinct (hand, object, q) is tested once and its outcome copied,
  // which is exact because a grasp's test is a function of the grasp alone.
  std::map<std::string, int> first_of;
  std::vector<int> distinct, copy_of;
  for (int i : indices) {
    const auto [it, fresh] = first_of.emplace(PoseKey(grasps.at(i)), i);
    if (fresh) distinct.push_back(i);
    copy_of.push_back(it->second);
  }
  if (options.started) options.started(static_cast<int>(distinct.size()));
  const std::map<int, GraspOutcome> tested = RunDistinctGrasps(assets, grasps, distinct, options);
  std::vector<GraspOutcome> outcomes;
  for (size_t k = 0; k < indices.size(); ++k) {
    outcomes.push_back(tested.at(copy_of[k]));
    outcomes.back().index = indices[k];
    if (copy_of[k] != indices[k]) outcomes.back().seconds = 0;  // no physics ran for the copy
  }
  return outcomes;
}

}  // namespace geomatch
