#pragma once
// The physics test of a batch of grasps (eval, shake-bench, synth's re-tests, Python): each
// hand and object loaded once, the grasps spread over forked worker processes (every result a
// function of its grasp alone), a repeated pose tested once, and each grasp's success
// probability from perturbed copies of it. The outcomes are the eval report's records
// (core/formats/report_file.h).
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/data/catalog.h"
#include "core/formats/report_file.h"
#include "core/sim/shake.h"

namespace geomatch {

// The hands and objects a batch needs, each loaded once (`hands` owns what `sim` points at; a
// caller that owns its hands may leave it empty).
struct GraspAssets {
  std::map<std::string, std::unique_ptr<HandModel>> hands;
  std::map<std::string, SimHand> sim;
  std::map<std::string, SimObject> objects;
};

// Loads grasp `index`'s hand and object into `assets` unless they are there, checks its pose,
// and prepares what `engine` builds once per object (MuJoCo's convex pieces) before any worker
// forks. Before any physics, and naming `file` and the grasp: an unknown hand or object, a bad
// URDF or mesh, or a degenerate pose is the file's fault, not a failed grasp. With
// `relative_hands`, a URDF path in the grasp is relative to `file` (a grasps file).
void LoadGraspAssets(const GraspEntry& grasp, int index, const std::string& file, bool relative_hands,
                     const DataRoot& root, Engine engine, GraspAssets* assets);

// What makes two grasps the same test: hand, object and the exact pose bytes.
std::string PoseKey(const GraspEntry& grasp);

// The report's record of one test.
GraspOutcome OutcomeOf(const ShakeResult& result, int index, const GraspEntry& grasp);

inline constexpr int kQualityConeEdges = 8;
// Settled contacts closer than this on one link count as one (m): a patch, not many points.
inline constexpr double kQualityMergeDistance = 0.005;
inline constexpr int kQualityMaxContacts = 16;
// Epsilon and volume of a test's settled contacts, and how many merged contacts they came from.
void AddQuality(const ShakeResult& result, const SimObject& object, const SimOptions& sim, GraspOutcome* outcome);
// The conventions AddQuality uses, as the report records them.
QualitySettings QualityConventions(const SimOptions& sim);

// Get a Grip's pose noise: 5 mm and 5 degrees (core/formats/report_file.h, TrialSettings).
TrialSettings DefaultTrials(int count, uint64_t seed);
// Trial k's pose of grasp q: the hand's base moved by a translation uniform in a ball of
// settings.translation_m and turned about its own origin, about a uniformly random axis, by an
// angle uniform in [0, settings.rotation_rad]; joints unchanged. Seeded by (seed, key, k), so a
// grasp's trials do not depend on its place in a batch.
Eigen::VectorXd PerturbedPose(const Eigen::VectorXd& q, const TrialSettings& settings, const std::string& key, int k);

struct BatchOptions {
  SimOptions sim = ProtocolOptions(Protocol::kGenDexGrasp);
  int jobs = 1;
  TrialSettings trials;  // count 0: the verdict alone
  // The quality measures at the settled contacts (core/eval/grasp_quality.h): the protocol's
  // friction, kQualityConeEdges edges, the object's radius as torque scale, the union space.
  bool quality = true;
  // Called in the parent before the tests with how many distinct poses there are, and after each
  // finished one with those done and held so far.
  std::function<void(int distinct)> started;
  std::function<void(int done, int held)> progress;
};

// Tests grasps[i] for every i of `indices` (assets loaded by LoadGraspAssets); outcomes in the
// order of `indices`. A worker that dies fails its grasp as a blow-up; an error inside a test
// fails it with the message.
std::vector<GraspOutcome> RunShakeBatch(const GraspAssets& assets, const std::vector<GraspEntry>& grasps,
                                        const std::vector<int>& indices, const BatchOptions& options);

// The whole test of one grasp in the calling process (what a worker runs): the verdict, and the
// trials when options.trials asks for them.
GraspOutcome TestGrasp(const SimHand& hand, const SimObject& object, const GraspEntry& grasp, int index,
                       const BatchOptions& options);

}  // namespace geomatch
