// geomatch synth: physically validated grasps for any hand on a list of objects, written as a
// grasp data set (core/data/grasp_dataset.h).
//
// Attempts are numbered per object and seeded by (seed, hand, object, attempt), run in forked
// workers, and committed to the grasps file strictly in attempt order until the object has its
// grasps, so the data set does not depend on the number of workers or on interruptions: a run
// that is killed and started again with the same command goes on from the last committed
// attempt and ends with the same records as a run that was never interrupted.
#include <time.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include "app/cli_range.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/hand_info_parts.h"
#include "app/progress.h"
#include "app/synth_causes.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/process_pool.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/grasp_eval.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/sim/convex_decomposition.h"
#include "core/synth/grasp_synth.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

constexpr int kCloudPoints = 2048;  // docs/PROTOCOL.md, "Inputs and point clouds"

struct SynthArgs {
  std::string hand, objects, out, keypoints, shard = "0/1", protocol = "gendexgrasp", engine = "ode";
  std::string* collisions = nullptr;  // --collisions, an override of the hand's collision matrix
  int per_object = 40, jobs = 0, max_attempts = 0;
  uint64_t seed = 0;
  double keypoint_radius = 0;
};


// The key an object has in the data set: its catalogue name, or a mesh file's stem.
nlohmann::json GeneratorSettings(const SynthOptions& o, const SimOptions& s, uint64_t seed) {
  nlohmann::json j = {{"method", "geomatch-synth-2"},
          {"seed", seed},
          {"rounds", o.rounds},
          {"iterations", o.iterations},
          {"temperature", o.temperature},
          {"cooling", o.cooling},
          {"weights", {o.w_distance, o.w_force_closure, o.w_penetration, o.w_self}},
          {"gates_m", {o.max_contact_distance, o.max_penetration, o.max_self_penetration}},
          {"shake", {{"dt", s.step / s.substeps}, {"settle_steps", s.settle_steps}, {"push_steps", s.push_steps},
                     {"success_m", s.success_displacement}, {"revision", kShakeTestRevision}}}};
  // Only when not the paper's, so data sets made before the protocol was selectable keep their id.
  if (s.protocol != Protocol::kGenDexGrasp) j["shake"]["protocol"] = ProtocolName(s.protocol);
  // Only when not ODE, likewise.
  if (s.engine != Engine::kOde) {
    j["shake"]["engine"] = EngineName(s.engine);
    j["shake"]["engine_revision"] = EngineRevision(s.engine);
    j["shake"]["dt"] = s.mujoco.timestep;
  }
  // Only when set, so data sets made before the setting existed keep their id.
  if (o.keypoint_radius > 0) j["keypoint_radius_m"] = o.keypoint_radius;
  // Issue 47: the links kept apart are the hand's collision matrix's checked pairs, no longer a
  // heuristic of fingers and depths. Deliberately always present, so a data set made before
  // (without this key) is refused rather than resumed with other self-collision pairs; the
  // hand's own matrix hash is in its manifest entry (data sets hold several hands).
  const CollisionMatrixSettings m;
  j["self_collision"] = {{"matrix_version", m.version},
                         {"tolerance_m", m.tolerance},
                         {"always_fraction", m.always_fraction},
                         {"spheres", {kSelfSphereSpacing, kSelfSpheresPerLink}}};
  return j;
}

nlohmann::json Metrics(const SynthCandidate& c) {
  nlohmann::json m = {{"energy",
                       {{"total", c.energy.total},
                        {"contact_distance_m", c.energy.distance},
                        {"force_closure", c.energy.force_closure},
                        {"penetration_m", c.energy.penetration},
                        {"self_penetration_m", c.energy.self_penetration}}},
                      {"contacts", c.contacts.size()},
                      {"solver_iterations", c.solver_iterations},
                      {"seconds", c.seconds}};
  if (c.gated) {
    m["test"] = {{"success", c.test.success},
                 {"blew_up", c.test.blew_up},
                 {"displacement_m", c.test.displacement},
                 {"initial_penetration_m", c.test.initial_penetration},
                 {"contacts", c.test.contacts_after_settle}};
  }
  return m;
}

double ProcessCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

struct ObjectWork {
  std::string name, key;
  int kept = 0, committed = 0;  // committed attempts: 0 .. committed-1
  CauseCounts rejections;       // of the committed attempts not kept
  int submitted = 0;            // attempts handed out: 0 .. submitted-1
  std::map<int, GraspRecord> waiting;  // finished, not yet committed (an earlier one is running)
  std::vector<Eigen::VectorXd> kept_q;  // of the committed kept grasps (the summary's diversity)
  double cpu_seconds = 0;
  // Counts a committed record.
  void Commit(const GraspRecord& r) {
    ++committed;
    if (r.kept) {
      ++kept;
      kept_q.push_back(r.q);
    } else {
      ++rejections[RejectionCause(r)];
    }
    cpu_seconds += r.metrics.value("cpu_seconds", 0.0);
  }
  bool Done(int per_object, int max_attempts) const { return kept >= per_object || committed >= max_attempts; }
};

// One synth run: the stages are Load (hand, keypoints, this shard's objects), WriteManifest
// (manifest and object clouds), Resume (what the grasps file holds), RunAttempts (the worker
// pool, committing in attempt order) and Summarise.
class SynthJob {
 public:
  SynthJob(const SynthArgs& a, const DataRoot& root)
      : a_(a), out_(a.out), hand_(LoadHand(a.hand, root)), keypoint_file_(KeypointFileFor(hand_, a.keypoints)),
        keypoints_(LoadKeypoints(keypoint_file_, hand_)),
        sim_(ProtocolOptions(ParseProtocol(a.protocol), ParseEngine(a.engine))) {
    if (a.per_object < 1) throw Error("--per-object must be at least 1");
    max_attempts_ = a.max_attempts > 0 ? a.max_attempts : std::max(100, 20 * a.per_object);
    std::tie(shard_i_, shard_n_) = ParseShard(a.shard);
    options_.keypoint_radius = a.keypoint_radius;
    // The matrix (and its override) before any object is loaded: a bad --collisions fails first.
    CollisionMatrix matrix = HandCollisionMatrix(hand_, a.collisions ? *a.collisions : "");
    LoadObjects(root);
    synth_hand_ = std::make_unique<SynthHand>(hand_, keypoints_, options_, std::move(matrix));
  }

  void Run() {
    PrepareOutput(out_, /*is_folder=*/true);
    WriteManifest();
    RecordWriter writer(DatasetGraspsPath(out_, hand_.name(), shard_i_, shard_n_));
    Resume(writer);
    RunAttempts(writer);
    Summarise();
  }

 private:
  void LoadObjects(const DataRoot& root);
  void WriteManifest();
  void Resume(const RecordWriter& writer);
  GraspRecord Attempt(int k, int attempt) const;
  void RunAttempts(RecordWriter& writer);
  void Summarise() const;

  const SynthArgs& a_;
  fs::path out_;
  HandModel hand_;
  fs::path keypoint_file_;
  KeypointSet keypoints_;
  int max_attempts_ = 0, shard_i_ = 0, shard_n_ = 1;
  SynthOptions options_;
  const SimOptions sim_;
  std::unique_ptr<SynthHand> synth_hand_;
  std::vector<ObjectWork> work_;
  std::vector<SynthObject> objects_;
};

// This shard's objects, loaded (and checked) before anything is written.
void SynthJob::LoadObjects(const DataRoot& root) {
  const std::vector<std::string> all_objects = ReadObjectList(a_.objects);
  for (size_t k = 0; k < all_objects.size(); ++k) {
    if (static_cast<int>(k % shard_n_) != shard_i_) continue;
    TriMesh mesh = LoadMesh(ResolveObject(all_objects[k], root));
    ObjectWork w;
    w.name = all_objects[k];
    w.key = ObjectKey(w.name);
    objects_.push_back(MakeSynthObject(w.key, std::move(mesh)));
    // MuJoCo's convex pieces before the workers fork, so that they share them.
    if (sim_.engine == Engine::kMujoco) ObjectPieces(objects_.back().sim);
    work_.push_back(std::move(w));
  }
  if (work_.empty()) throw Error("shard " + a_.shard + " has no objects (" + std::to_string(all_objects.size()) + " listed)");
}

// The manifest and the object clouds (written once, atomically).
void SynthJob::WriteManifest() {
  Manifest update;
  update.generator = GeneratorSettings(options_, sim_, a_.seed);
  ManifestHand mh;
  if (IsUrdfPath(hand_.ref())) mh.source = HandRefFor(hand_, out_ / "manifest.json");
  mh.dof = hand_.NumDof();
  for (int d = 0; d < hand_.NumDof(); ++d) mh.joints.push_back(hand_.joints()[hand_.DofJoint(d)].name);
  mh.keypoints = ReadJsonFile(keypoint_file_);
  mh.keypoints_hash = HashText(mh.keypoints.dump());
  mh.collision_matrix = synth_hand_->collision_matrix().Hash(hand_);
  if (hand_.profile().mimic_limits != HandProfile::MimicLimits::kNarrow) {
    mh.mimic_limits = MimicLimitsName(hand_.profile().mimic_limits);
  }
  update.hands[hand_.name()] = mh;
  for (size_t k = 0; k < work_.size(); ++k) {
    update.objects[work_[k].key] = {fs::relative(CloudFile(out_, work_[k].key), out_).string(), kCloudPoints,
                                    work_[k].name};
  }
  UpdateManifest(out_, update);
  for (size_t k = 0; k < work_.size(); ++k) {
    const fs::path cloud = CloudFile(out_, work_[k].key);
    if (fs::exists(cloud)) continue;
    fs::create_directories(cloud.parent_path());
    WritePointCloud(cloud,
                    SampleSurface(objects_[k].sim.mesh, kCloudPoints, AttemptSeed(a_.seed, "cloud", work_[k].key, 0)).cloud);
  }
}

// Resume: what the grasps file already holds.
void SynthJob::Resume(const RecordWriter& writer) {
  std::map<std::string, int> index_of;
  for (size_t k = 0; k < work_.size(); ++k) index_of[work_[k].key] = static_cast<int>(k);
  for (const GraspRecord& r : writer.existing()) {
    const auto it = index_of.find(r.object);
    if (it == index_of.end() || r.hand != hand_.name()) continue;
    ObjectWork& w = work_[it->second];
    if (r.attempt != w.committed) {
      throw Error(DatasetGraspsPath(out_, hand_.name(), shard_i_, shard_n_).string() + ": attempt " +
                  std::to_string(r.attempt) + " on '" + r.object + "' is out of order (expected " +
                  std::to_string(w.committed) + ")");
    }
    w.Commit(r);
  }
  for (ObjectWork& w : work_) w.submitted = w.committed;
  int resumed = 0;
  for (const ObjectWork& w : work_) resumed += w.committed;
  if (writer.repaired()) std::cerr << "synth: cut off a torn last record (an interrupted run)\n";
  if (resumed) std::cerr << "synth: resuming after " << resumed << " committed attempt(s)\n";
}

// One attempt, run in a worker: never throws (a failure is a rejected record).
GraspRecord SynthJob::Attempt(int k, int attempt) const {
  GraspRecord r;
  r.hand = hand_.name();
  r.object = work_[k].key;
  r.attempt = attempt;
  r.seed = AttemptSeed(a_.seed, hand_.name(), work_[k].key, attempt);
  try {
    // CPU time, not wall time: the rate must not depend on what else the machine runs.
    const double cpu_start = ProcessCpuSeconds();
    const SynthCandidate c = SynthesizeGrasp(*synth_hand_, objects_[k], r.seed, options_, sim_);
    r.kept = c.kept;
    r.q = c.q;
    r.rejection = c.rejection;
    r.metrics = Metrics(c);
    if (!c.cause.empty()) r.metrics["cause"] = c.cause;
    r.metrics["cpu_seconds"] = ProcessCpuSeconds() - cpu_start;
  } catch (const std::exception& e) {
    r.q = RestPose(hand_);
    r.rejection = std::string("synthesis error: ") + e.what();
    r.metrics = {{"cause", "synthesis error"}};
  }
  return r;
}

void SynthJob::RunAttempts(RecordWriter& writer) {
  const int jobs = a_.jobs > 0 ? a_.jobs : DefaultJobs();
  std::cerr << "synth: " << hand_.name() << " on " << work_.size() << " object(s) (shard " << a_.shard << "), "
            << a_.per_object << " grasps each, " << jobs << " worker(s), at most " << max_attempts_
            << " attempts per object\n";
  ProcessPool pool(jobs, [&](const std::string& task) {
    std::istringstream in(task);
    int k = 0, attempt = 0;
    in >> k >> attempt;
    return ToJson(Attempt(k, attempt)).dump();
  });
  Progress progress("synth " + hand_.name(), a_.per_object * static_cast<int>(work_.size()), "grasps");
  auto report = [&] {
    int kept = 0, committed = 0;
    for (const ObjectWork& w : work_) {
      kept += std::min(w.kept, a_.per_object);
      committed += w.committed;
    }
    progress.Update(kept, std::to_string(committed) + " attempts");
  };
  // Hands out attempts while objects still need grasps, about as many ahead per object as its
  // acceptance so far says it needs (at least one per worker in all).
  auto refill = [&] {
    for (bool added = true; added && pool.Pending() < 2 * jobs;) {
      added = false;
      for (size_t k = 0; k < work_.size() && pool.Pending() < 2 * jobs; ++k) {
        ObjectWork& w = work_[k];
        if (w.Done(a_.per_object, max_attempts_) || w.submitted >= max_attempts_) continue;
        const double acceptance = std::max(0.1, (w.kept + 1.0) / (w.committed + 2.0));
        const int ahead = w.submitted - w.committed;
        if (ahead >= std::max(1.0, std::ceil((a_.per_object - w.kept) / acceptance))) continue;
        pool.Submit(std::to_string(k) + " " + std::to_string(w.submitted++));
        added = true;
      }
    }
  };
  report();
  refill();
  while (auto result = pool.Next()) {
    std::istringstream in(result->task);
    int k = 0, attempt = 0;
    in >> k >> attempt;
    ObjectWork& w = work_[k];
    GraspRecord r;
    if (result->lost) {
      r.hand = hand_.name();
      r.object = w.key;
      r.attempt = attempt;
      r.seed = AttemptSeed(a_.seed, hand_.name(), w.key, attempt);
      r.q = RestPose(hand_);
      r.rejection = "worker process died (" + result->result + ")";
      r.metrics = {{"cause", "worker died"}};
    } else {
      r = RecordFromJson(nlohmann::json::parse(result->result), "worker result");
    }
    if (!w.Done(a_.per_object, max_attempts_)) w.waiting.emplace(attempt, std::move(r));
    // Commit in attempt order until the object has its grasps; later results are dropped.
    for (auto it = w.waiting.find(w.committed); it != w.waiting.end() && !w.Done(a_.per_object, max_attempts_);
         it = w.waiting.find(w.committed)) {
      writer.Append(it->second);
      w.Commit(it->second);
      w.waiting.erase(it);
    }
    if (w.Done(a_.per_object, max_attempts_)) w.waiting.clear();
    report();
    refill();
  }
}

nlohmann::json CountsJson(const CauseCounts& counts) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [cause, n] : counts) j[cause] = n;
  return j;
}

// Per object, and the batch's rate, acceptance and diversity (docs/PROTOCOL.md, "Metrics"), and
// why the attempts not kept were rejected.
void SynthJob::Summarise() const {
  std::vector<GraspOutcome> kept_outcomes;
  int kept = 0, committed = 0;
  double cpu = 0;
  CauseCounts rejections;
  nlohmann::json per_object = nlohmann::json::object();
  std::cout << "object                              kept  attempts  acceptance  "
               "rejected (most frequent first)\n";
  for (const ObjectWork& w : work_) {
    kept += w.kept;
    committed += w.committed;
    cpu += w.cpu_seconds;
    for (const auto& [cause, n] : w.rejections) rejections[cause] += n;
    char line[160];
    std::snprintf(line, sizeof line, "%-34s %5d %9d %10.0f%%  ", w.key.c_str(), w.kept, w.committed,
                  w.committed ? 100.0 * w.kept / w.committed : 0.0);
    std::cout << line << (w.rejections.empty() ? "-" : DescribeCauses(w.rejections, 2))
              << (w.kept < a_.per_object ? "  (short: --max-attempts reached)" : "") << "\n";
    per_object[w.key] = {
        {"kept", w.kept}, {"attempts", w.committed}, {"rejections", CountsJson(w.rejections)}};
    for (const Eigen::VectorXd& q : w.kept_q) {
      GraspOutcome o;
      o.hand = hand_.name();
      o.object = w.key;
      o.success = true;
      o.q = q;
      kept_outcomes.push_back(o);
    }
  }
  const std::string& name = hand_.name();
  const auto summary = geomatch::Summarise(kept_outcomes);
  const double div_a = summary.count(name) ? summary.at(name).diversity_object : 0;
  const double div_b = summary.count(name) ? summary.at(name).diversity_pooled : 0;
  const double rate = cpu > 0 ? kept / (cpu / 60) : 0;
  char text[320];
  std::snprintf(text, sizeof text,
                "%s: %d grasps kept of %d attempts (%.0f%%), %.1f kept per CPU-minute, diversity (a) %.3f rad, "
                "(b) %.3f rad -> %s\n",
                name.c_str(), kept, committed, committed ? 100.0 * kept / committed : 0.0, rate, div_a, div_b,
                out_.string().c_str());
  std::cout << text;
  if (!rejections.empty())
    std::cout << name << ": rejected " << DescribeCauses(rejections, 4) << "\n";
  const fs::path summary_file = out_ / (shard_n_ > 1 ? "summary-" + name + ".shard-" + std::to_string(shard_i_) + ".json"
                                                     : "summary-" + name + ".json");
  WriteJsonFileAtomically(summary_file,
                          {{"hand", name},
                           {"kept", kept},
                           {"attempts", committed},
                           {"acceptance", committed ? double(kept) / committed : 0.0},
                           {"cpu_seconds", cpu},
                           {"kept_per_cpu_minute", rate},
                           {"diversity_object_rad", div_a},
                           {"diversity_pooled_rad", div_b},
                           {"rejections", CountsJson(rejections)},
                           {"collision_matrix", synth_hand_->collision_matrix().Hash(hand_)},
                           {"objects", per_object}});
}

void RunSynth(const SynthArgs& a, const DataRoot& root) { SynthJob(a, root).Run(); }

}  // namespace

void AddSynthCommand(CLI::App& app) {
  static SynthArgs a;
  auto* cmd = app.add_subcommand("synth", "synthesise physically validated grasps into a data set (resumable)");
  std::string* data = AddDataOption(cmd);
  cmd->add_option("--hand", a.hand, "hand name or URDF")->required();
  cmd->add_option("--objects", a.objects, "object list file (one name per line) or a,b,c")->required();
  cmd->add_option("--per-object", a.per_object, "validated grasps to keep per object")->capture_default_str();
  cmd->add_option("--max-attempts", a.max_attempts, "attempts per object at most (default max(100, 20 x per-object))");
  cmd->add_option("--keypoints", a.keypoints, "keypoint JSON (default: the hand's own)");
  AddProtocolOption(cmd, &a.protocol, "physics test a grasp must pass to be kept: gendexgrasp or gravity");
  AddEngineOption(cmd, &a.engine);
  cmd->add_option("--seed", a.seed, "base seed of all attempts")->capture_default_str();
  cmd->add_option("--keypoint-radius", a.keypoint_radius,
                  "m: contacts only this near a keypoint of the same finger or the palm (0: anywhere on it)")
      ->check(FiniteRange(0.0, 0.2))
      ->capture_default_str();
  cmd->add_option("-j,--jobs", a.jobs, "worker processes (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", a.shard, "objects i, i+N, ... of the list only (split across machines)")
      ->capture_default_str();
  cmd->add_option("-o,--out", a.out, "data-set folder (created; an existing one is resumed)")->required();
  a.collisions = AddCollisionsOption(cmd);
  cmd->callback([data] { RunSynth(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
