// geomatch demo: the main job, end to end. On the built-in default (the project's two hands and
// generated objects, no outside data, CPU only) it
//   1. writes the objects: a family of boxes, cylinders, spheres and a torus for training and
//      three shapes of other sizes held out from it;
//   2. synthesises a grasp data set for every hand on the training objects (geomatch synth);
//   3. trains the cpu preset on it (geomatch train);
//   4. predicts grasps on the held-out objects with IK (geomatch predict), and makes the two
//      baselines there (geomatch baseline --method random | approach);
//   5. runs the shake test on all of them (geomatch eval);
//   6. writes <out>/report.md and <out>/index.html: the success table (GeoMatch against both
//      baselines), per-object results, the loss curve, snapshots of every GeoMatch grasp and the
//      contact-likelihood heatmaps behind them.
// Every step is one of the project's own commands, run as a child process with its output in
// <out>/logs/; synthesis and training resume, so rerunning after an interruption loses nothing.
// `--real` runs the same job on the five GenDexGrasp hands and objects (GEOMATCH_DATA).
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "app/cli_range.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "app/demo/demo.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/formats/grasps_file.h"
#include "core/formats/likelihood_maps_file.h"
#include "core/formats/pose_file.h"
#include "core/geometry/point_cloud_io.h"

namespace geomatch::app {
namespace {

// The job's stages, in order: Synthesise, TrainModels, PredictHeldOut, ShakeTests, Report.
class DemoJob {
 public:
  DemoJob(const DemoArgs& a, DataRoot root, const fs::path& self)
      : a_(a), root_(std::move(root)), out_(fs::absolute(a.out)) {
    plan_ = MakePlan(a_, root_, out_);
    ex_ = MakeExperiments(a_, plan_, out_);
    curve_ = MakeTriesCurve(a_);
    const int synth_steps = a_.dataset.empty() ? static_cast<int>(plan_.hands.size()) : 0;
    const int ceiling_steps = curve_.ceiling > 0 ? static_cast<int>((plan_.hands.size() + 1) * curve_.protocols.size()) : 0;
    const int curve_steps = curve_.enabled() ? static_cast<int>(curve_.seeds.size() - 1 +
                                                                CurveMethods().size() * curve_.protocols.size()) +
                                                   ceiling_steps
                                             : 0;
    run_ = std::make_unique<Runner>(self, out_ / "logs",
                                    synth_steps + ex_.Trainings(plan_, a_) + static_cast<int>(plan_.hands.size()) + 3 +
                                        static_cast<int>(ex_.variants.size()) + curve_steps + 1);
    if (root_) data_ = {"--data", root_->string()};
    jobs_ = std::to_string(a_.jobs > 0 ? a_.jobs : DefaultJobs());
    dataset_ = a_.dataset.empty() ? out_ / "dataset" : fs::path(a_.dataset);
  }

  void Run() {
    const auto t0 = std::chrono::steady_clock::now();
    if (a_.dataset.empty()) Synthesise();
    TrainModels();
    SynthesiseTruth();
    fs::create_directories(out_ / "grasps");
    fs::create_directories(out_ / "snapshots");
    for (const std::string& h : plan_.hands) {
      run_->Title(h + ": predict, baselines and snapshots on " + std::to_string(plan_.test.size()) + " held-out object(s)");
      for (const std::string& o : plan_.test) PredictHeldOut(h, o);
    }
    ShakeTests();
    CurveTests();
    if (curve_.ceiling > 0) CeilingTests();
    Report(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }

 private:
  std::vector<std::string> WithData(std::vector<std::string> args) const {
    args.insert(args.end(), data_.begin(), data_.end());
    return args;
  }
  // The shake test of a joined grasps file under `protocol` on the run's engine.
  std::vector<std::string> Eval(const fs::path& grasps, const std::string& protocol, const fs::path& report) const {
    return WithData({"eval", "--grasps", grasps.string(), "--protocol", protocol, "--engine", a_.engine, "-j", jobs_, "-o",
                     report.string()});
  }
  void Train(const std::string& title, const std::string& name, const std::string& hands, const fs::path& run_dir,
             const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"train", "--dataset", dataset_.string(), "--preset", "cpu", "--hands", hands};
    if (a_.train_per_object > 0 && std::find(extra.begin(), extra.end(), "--per-object") == extra.end()) {
      args.insert(args.end(), {"--per-object", std::to_string(a_.train_per_object)});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--epochs") == extra.end()) {
      args.insert(args.end(), {"--epochs", std::to_string(plan_.epochs)});
    }
    args.insert(args.end(), {"-o", run_dir.string()});
    run_->Run(title, name, WithData(args));
  }
  void Synthesise();
  void SynthesiseTruth();
  void TrainModels();
  void PredictHeldOut(const std::string& hand, const std::string& object);
  void Snapshots(const std::string& hand, const std::string& object, const std::string& stem, const fs::path& pred,
                 const fs::path& maps);
  void CurvePredictions(const std::string& hand, const std::string& object, const std::string& stem);
  void CeilingPredictions(const std::string& hand, const std::string& object, const std::string& stem);
  void ShakeTests();
  void CurveTests();
  void CeilingTests();
  void Report(double seconds);

  const DemoArgs& a_;
  DataRoot root_;
  fs::path out_, dataset_;
  Plan plan_;
  Experiments ex_;
  std::unique_ptr<Runner> run_;
  std::vector<std::string> data_;
  std::string jobs_;
  std::map<std::string, std::vector<fs::path>> files_;  // method -> grasps files
  std::vector<Snapshot> snaps_;
  std::vector<MethodResult> methods_;
  TriesCurve curve_;
  std::map<std::string, std::vector<std::pair<fs::path, uint64_t>>> curve_files_;  // method -> (grasps file, seed)
  std::map<std::string, std::vector<fs::path>> ceiling_files_;                    // protocol -> grasps files
  std::map<std::string, GraspDataset> truth_;            // protocol -> the ceiling's ground truth, read once
  std::map<std::string, std::string> truth_hand_names_;  // plan hand -> its name in those data sets
  CurveResults curve_results_;
};

// A data set for every hand on the training objects.
void DemoJob::Synthesise() {
  const std::string list = JoinList(plan_.train);
  for (const std::string& h : plan_.hands) {
    run_->Run("synthesise " + std::to_string(plan_.per_object) + " grasps per object for " + h + " on " +
                  std::to_string(plan_.train.size()) + " objects",
              "synth-" + h,
              WithData({"synth", "--hand", h, "--objects", list, "--per-object", std::to_string(plan_.per_object),
                        "--engine", a_.engine, "--keypoint-radius", std::to_string(a_.keypoint_radius), "-j", jobs_, "-o", dataset_.string()}));
  }
}

// The ceiling's ground truth (--ceiling N): grasps on the held-out objects that hold under each
// protocol, made as the training data is (same keypoint radius), one data set per protocol.
void DemoJob::SynthesiseTruth() {
  if (curve_.ceiling == 0) return;
  const std::string n = std::to_string(curve_.ceiling);
  for (const std::string& h : plan_.hands) truth_hand_names_[h] = LoadHand(h, root_).name();
  for (const std::string& p : curve_.protocols) {
    for (const std::string& h : plan_.hands) {
      run_->Run("synthesise " + n + " grasps per held-out object for " + h + " that hold under the " + p +
                    " test (the ceiling's ground truth)",
                "truth-" + p + "-" + h,
                WithData({"synth", "--hand", h, "--objects", JoinList(plan_.test), "--per-object", n, "--protocol", p,
                          "--engine", a_.engine, "--keypoint-radius", std::to_string(a_.keypoint_radius), "-j", jobs_, "-o",
                          curve_.TruthDir(out_, p).string()}));
    }
    truth_.emplace(p, GraspDataset::Open(curve_.TruthDir(out_, p)));
  }
}

void DemoJob::TrainModels() {
  const std::string hands = JoinList(plan_.hands);
  Train("train the cpu preset for " + std::to_string(plan_.epochs) + " epochs", "train", hands, ex_.main_model.parent_path());
  // The comparison's other training seeds (the main model is its first).
  for (size_t i = 1; i < curve_.seeds.size(); ++i) {
    const std::string seed = std::to_string(curve_.seeds[i]);
    Train("train the cpu preset with seed " + seed + " (the comparison against tries)", "train-seed" + seed, hands,
          curve_.ModelDir(out_, i), {"--seed", seed});
  }
  // Table 2: the same training on each hand's grasps alone (model-<hand>/).
  if (ex_.single) {
    for (const std::string& h : plan_.hands) {
      Train("train the cpu preset on " + h + " alone (single-embodiment model)", "train-" + h, h, out_ / ("model-" + h));
    }
  }
  // The new-hand story: a model of the other hands, then fine-tuned on a few grasps per object of
  // the new one (its keypoints annotated, its data small): model-without-<H>/, model-<H>-n<N>/.
  if (a_.new_hand.empty()) return;
  std::vector<std::string> without;
  for (const std::string& h : plan_.hands) {
    if (h != a_.new_hand) without.push_back(h);
  }
  const std::string others = JoinList(without);
  Train("train the cpu preset without " + a_.new_hand + " (" + others + ")", "train-without-" + a_.new_hand, others,
        ex_.new_hand_base);
  for (int n : ex_.new_hand_sizes) {
    Train("fine-tune on " + std::to_string(n) + " grasps per object of " + a_.new_hand, "finetune-" + std::to_string(n),
          a_.new_hand, ex_.TunedModel(out_, a_.new_hand, n),
          {"--per-object", std::to_string(n), "--init", (ex_.new_hand_base / "last.pt").string(), "--epochs",
           std::to_string(kFineTuneEpochs)});
  }
}

// GeoMatch, the variants and both baselines on one held-out object, plan.grasps per hand.
void DemoJob::PredictHeldOut(const std::string& h, const std::string& o) {
  const std::string stem = h + "-" + ObjectKey(o);
  const fs::path pred = out_ / "grasps" / (stem + ".geomatch.json"), maps = out_ / "grasps" / (stem + ".maps.json");
  auto predict = [&](const fs::path& model, const std::vector<std::string>& extra, const fs::path& grasps) {
    std::vector<std::string> args = {"predict", "--model", model.string(), "--hand", h, "--object", o, "--topk", plan_.ranks};
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"-o", grasps.string()});
    return WithData(args);
  };
  auto baseline = [&](const std::string& method, const std::vector<std::string>& extra, const fs::path& grasps) {
    std::vector<std::string> args = {"baseline", "--method", method, "--hand", h, "--object", o, "--count",
                                     std::to_string(plan_.grasps), "-o", grasps.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return WithData(args);
  };
  // The model is an input: a retrained model in the same folder redoes its predictions.
  run_->RunOnce("", "predict-" + stem, predict(ex_.main_model, {"--maps", maps.string()}, pred), pred, {ex_.main_model});
  files_["geomatch"].push_back(pred);
  for (const Variant& v : ex_.variants) {
    if (!v.only_hand.empty() && v.only_hand != h) continue;
    const fs::path grasps = out_ / "grasps" / (stem + "." + v.key + ".json");
    if (!v.baseline.empty()) {
      run_->RunOnce("", v.key + "-" + stem, baseline(v.baseline, v.flags, grasps), grasps);
    } else {
      const fs::path model = v.model.empty() ? out_ / ("model-" + h) / "best.pt" : v.model;
      run_->RunOnce("", "predict-" + v.key.substr(std::string("geomatch-").size()) + "-" + stem, predict(model, v.flags, grasps),
                    grasps);
    }
    files_[v.key].push_back(grasps);
  }
  for (const char* method : {"random", "approach"}) {
    const fs::path b = out_ / "grasps" / (stem + "." + method + ".json");
    run_->RunOnce("", std::string(method) + "-" + stem, baseline(method, {}, b), b);
    files_[method].push_back(b);
  }
  if (curve_.enabled()) CurvePredictions(h, o, stem);
  if (curve_.ceiling > 0) CeilingPredictions(h, o, stem);
  Snapshots(h, o, stem, pred, maps);
}

// The comparison's grasps on one held-out object: per seed, every method's best of its first k
// tries for each k (predict/baseline --tries), as many grasps as the main table's.
void DemoJob::CurvePredictions(const std::string& h, const std::string& o, const std::string& stem) {
  for (size_t i = 0; i < curve_.seeds.size(); ++i) {
    const std::string seed = std::to_string(curve_.seeds[i]);
    for (const CurveMethod& m : CurveMethods()) {
      const fs::path grasps = out_ / "grasps" / (stem + ".tries-" + m.key + "-s" + seed + ".json");
      std::vector<std::string> args;
      if (m.key == "geomatch") {
        args = {"predict", "--model", (curve_.ModelDir(out_, i) / "best.pt").string(), "--topk", plan_.ranks};
        if (plan_.sampled_first) args.insert(args.end(), {"--first-chain", "sampled"});
        if (plan_.spread > 0) args.insert(args.end(), {"--spread", std::to_string(plan_.spread)});
      } else {
        args = {"baseline", "--method", m.key, "--count", std::to_string(plan_.grasps)};
      }
      args.insert(args.end(), {"--hand", h, "--object", o, "--tries", curve_.TriesList(), "--seed", seed, "-o", grasps.string()});
      std::vector<fs::path> inputs;
      if (m.key == "geomatch") inputs.push_back(curve_.ModelDir(out_, i) / "best.pt");
      run_->RunOnce("", "tries-" + m.key + "-" + stem + "-s" + seed, WithData(args), grasps, inputs);
      curve_files_[m.key].emplace_back(grasps, curve_.seeds[i]);
    }
  }
}

// The ceiling's grasps on one held-out object: each protocol's truth grasps of the hand there,
// their own contacts through the pose step. An object the synthesis found no grasp on is left out.
void DemoJob::CeilingPredictions(const std::string& h, const std::string& o, const std::string& stem) {
  const std::string& hand = truth_hand_names_.at(h);
  for (const std::string& p : curve_.protocols) {
    const fs::path truth = curve_.TruthDir(out_, p);
    if (truth_.at(p).Kept(hand, ObjectKey(o)).empty()) {
      std::cerr << "  no " << h << " grasp on " << ObjectKey(o) << " holds under the " << p
                << " test: the ceiling leaves that pair out\n";
      continue;
    }
    const fs::path grasps = out_ / "grasps" / (stem + ".truth-" + p + ".json");
    run_->RunOnce("", "truth-" + p + "-" + stem,
                  WithData({"baseline", "--method", "true-contacts", "--dataset", truth.string(), "--count",
                            std::to_string(curve_.ceiling), "--hand", h, "--object", o, "-o", grasps.string()}),
                  grasps, {DatasetGraspsPath(truth, hand)});
    ceiling_files_[p].push_back(grasps);
  }
}

// The rank-0 grasp and keypoint 0's likelihood map, rendered.
void DemoJob::Snapshots(const std::string& h, const std::string& o, const std::string& stem, const fs::path& pred,
                        const fs::path& maps) {
  const fs::path pose = out_ / "grasps" / (stem + ".rank0.pose.json");
  WritePose(pose, h, ReadGrasps(pred).at(0).q);
  const LikelihoodMaps m = ReadLikelihoodMaps(maps);
  PointCloud cloud;
  cloud.points = m.points;
  const fs::path ply = out_ / "grasps" / (stem + ".cloud.ply"), values = out_ / "grasps" / (stem + ".pf0.txt");
  WritePointCloud(ply, cloud);
  std::ostringstream text;
  for (float x : m.likelihood.at(0)) text << static_cast<double>(x) << "\n";
  WriteTextAtomically(values, text.str());
  Snapshot s{h, ObjectKey(o), "snapshots/" + stem + ".grasp.png", "snapshots/" + stem + ".pf0.png", 0};
  std::vector<std::string> render = {"render", "--hand", h, "--object", o, "--q", pose.string(), "--view",
                                     "iso,front", "--size", "800x400", "-o", (out_ / s.grasp_png).string()};
  if (const auto keypoints = DefaultKeypointFile(LoadHand(h, root_))) {
    render.insert(render.end(), {"--keypoints", keypoints->string()});
  }
  run_->RunOnce("", "render-" + stem, WithData(render), out_ / s.grasp_png, {pose});
  run_->RunOnce("", "heatmap-" + stem,
                WithData({"render", "--object", o, "--cloud", ply.string(), "--scalar", values.string(), "--scalar-title",
                          "P_F keypoint 0", "--view", "iso,top", "--size", "800x400", "-o", (out_ / s.heatmap_png).string()}),
                out_ / s.heatmap_png, {ply, values});
  snaps_.push_back(s);
}

// Each method's grasps joined into one file (header fields dropped) and shake-tested.
void DemoJob::ShakeTests() {
  struct Column {
    std::string method, label, group;
  };
  std::vector<Column> labels = {
      {"geomatch", "GeoMatch", ""}, {"random", "random contacts + IK", ""}, {"approach", "approach and close", ""}};
  for (const Variant& v : ex_.variants) labels.push_back({v.key, v.label, v.group});
  for (const auto& [method, label, group] : labels) {
    const fs::path joined = out_ / ("grasps-" + method + ".json"), report = out_ / ("eval-" + method + ".json");
    WriteGraspsFile(joined, JoinGraspsFiles(files_[method], joined), -1);
    run_->RunOnce("shake test: " + label, "eval-" + method,
                  Eval(joined, "gendexgrasp", report), report, {joined});
    methods_.push_back(Summary(label, report));
    methods_.back().group = group;
  }
}

// Each method's comparison grasps, every seed joined, shake-tested under each protocol.
void DemoJob::CurveTests() {
  if (!curve_.enabled()) return;
  for (const CurveMethod& m : CurveMethods()) {
    std::vector<fs::path> files;
    std::vector<uint64_t> seed_of;
    for (const auto& [file, seed] : curve_files_[m.key]) {
      files.push_back(file);
      seed_of.insert(seed_of.end(), ReadGrasps(file).size(), seed);
    }
    const fs::path joined = out_ / ("grasps-tries-" + m.key + ".json");
    const GraspsFile joined_file = JoinGraspsFiles(files, joined);  // read once, for every protocol
    WriteGraspsFile(joined, joined_file, -1);
    for (const std::string& protocol : curve_.protocols) {
      const fs::path report = out_ / ("eval-tries-" + m.key + "-" + protocol + ".json");
      run_->RunOnce("shake test (" + protocol + "): " + m.label + ", best of " + curve_.TriesList() + " tries",
                    "eval-tries-" + m.key + "-" + protocol,
                    Eval(joined, protocol, report), report, {joined});
      AddCurveReport(joined_file.grasps, report, seed_of, m.key, protocol, &curve_results_);
    }
  }
}

// The ceiling's grasps under the protocol they were kept under, as one try each.
void DemoJob::CeilingTests() {
  for (const std::string& p : curve_.protocols) {
    const std::string title = "shake test (" + p + "): " + kCeilingMethod.label;
    if (ceiling_files_[p].empty()) {
      run_->Title(title + ": no held-out grasp to test");
      continue;
    }
    const fs::path joined = out_ / ("grasps-truth-" + p + ".json"), report = out_ / ("eval-truth-" + p + ".json");
    GraspsFile file = JoinGraspsFiles(ceiling_files_[p], joined);
    for (GraspEntry& e : file.grasps) e.tries = 1;
    WriteGraspsFile(joined, file, -1);
    run_->RunOnce(title, "eval-truth-" + p,
                  Eval(joined, p, report), report, {joined});
    AddCurveReport(file.grasps, report, std::vector<uint64_t>(file.grasps.size(), 0), kCeilingMethod.key, p,
                   &curve_results_);
  }
}

void DemoJob::Report(double total) {
  WriteReport(out_, plan_, methods_, snaps_, run_->seconds(), total, curve_, curve_results_);
  run_->Title("report");
  std::cout << "\nsuccess on " << plan_.test.size() << " held-out object(s), " << plan_.grasps
            << " grasps per hand and object:\n";
  size_t width = 0;
  for (const MethodResult& m : methods_) width = std::max(width, m.label.size());
  for (const MethodResult& m : methods_) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(width + 2)) << m.label << Percent(m.successes, m.grasps)
              << "\n";
  }
  if (run_->reused() > 0) std::cout << run_->reused() << " steps were done by an earlier run and not redone\n";
  std::cout << "report: " << (out_ / "index.html").string() << " and report.md (" << std::lround(total) << " s)\n";
}

void RunDemo(const DemoArgs& a, const std::string& data_flag) {
  const DataRoot root = ResolveDataRoot(data_flag);
  if (a.real && !root) throw Error("--real needs the GenDexGrasp data (--data or GEOMATCH_DATA)");
  DemoJob job(a, root, SelfExecutable("demo"));
  job.Run();
}

}  // namespace

void AddDemoCommand(CLI::App& app) {
  static DemoArgs a;
  auto* cmd = app.add_subcommand(
      "demo", "Main job: synthesise, train, predict on held-out objects, shake-test against baselines, report");
  cmd->add_option("-o,--out", a.out, "report folder (resumes what is there)")->capture_default_str();
  cmd->add_option("--hands", a.hands, "hands (a,b); default: the built-in gripper2,gripper3, or the five with --real");
  cmd->add_option("--train-objects", a.train_objects, "training objects (a,b or a list file; names or meshes)");
  cmd->add_option("--test-objects", a.test_objects, "held-out objects (a,b or a list file, e.g. assets/splits/heldout_nonconvex.txt)");
  cmd->add_option("--dataset", a.dataset, "train on this existing data set instead of synthesising one");
  cmd->add_option("--train-per-object", a.train_per_object,
                  "train on the first N kept grasps per hand and object of the data set only (train --per-object; a "
                  "learning curve's sizes from one data set)")
      ->check(CLI::Range(1, 100000));
  AddEngineOption(cmd, &a.engine);
  cmd->add_option("--per-object", a.per_object, "synthesised grasps per hand and object (default 40; quick 2)");
  cmd->add_option("--epochs", a.epochs, "training epochs (default 30; quick 1)");
  cmd->add_option("--keypoint-radius", a.keypoint_radius,
                  "synthesise with contacts only this near (m) a keypoint of the same finger or the palm, so the "
                  "training labels mark where the hand touches (synth --keypoint-radius; 0: anywhere)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 0.2));
  cmd->add_option("--ranks", a.ranks, "keypoint-0 ranks of the GeoMatch grasps (one each; baselines make as many)")
      ->capture_default_str();
  cmd->add_option("--new-hand", a.new_hand,
                  "leave this hand out of a second model, then fine-tune that on 2, 5, 10, 20 of its grasps per object");
  cmd->add_flag("--single", a.single,
                "also train one model per hand on its grasps alone and compare it (single- vs multi-embodiment, Table 2)");
  cmd->add_flag("--robustness", a.robustness,
                "also predict from noisy (1 mm), partial (table-top cut) and noisy partial clouds (Table 3)");
  cmd->add_flag("--ablations", a.ablations,
                "also predict with AR contacts kept within the hand's keypoint reach (predict --reach) and with "
                "every keypoint weighted 1 in IK (--unflagged-weight 1), and report them beside");
  cmd->add_option("--candidates", a.candidates,
                  "also report every method with each grasp the best-touching of N tries (N AR chains for GeoMatch, "
                  "N draws for the baselines)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--tries", a.tries,
                  "also compare the methods at equal effort: success against tries per grasp (like 1,2,4,8,16), each "
                  "grasp the best-touching of its first k tries, with 95% intervals and curves in the report");
  cmd->add_option("--seeds", a.seeds, "with --tries: training seeds (42, 43, ...; also the methods' sampling seeds)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10));
  cmd->add_option("--protocols", a.protocols, "with --tries: the physics tests to compare under (gendexgrasp,gravity)")
      ->capture_default_str();
  cmd->add_option("--first-chain", a.first_chain,
                  "with --tries: GeoMatch's first try is the arg-max chain (the paper's) or, with sampled, a sampled "
                  "chain like the others (predict --first-chain)")
      ->capture_default_str()
      ->check(CLI::IsMember({"argmax", "sampled"}));
  cmd->add_option("--spread", a.spread,
                  "with --tries: GeoMatch's AR steps score a vertex by its logit minus this times the chain's "
                  "one-sidedness (predict --spread; 0: the paper's decoding)")
      ->capture_default_str()
      ->check(FiniteRange(0.0, 100.0));
  cmd->add_option("--ceiling", a.ceiling,
                  "with --tries: also synthesise N grasps per hand and held-out object that hold under each protocol, "
                  "and report their own contacts through the pose step (baseline --method true-contacts): what a "
                  "perfect contact predictor would get with one try")
      ->capture_default_str()
      ->check(CLI::Range(0, 20));
  cmd->add_option("-j,--jobs", a.jobs, "worker processes for synthesis and the shake tests (default: all cores)");
  cmd->add_flag("--real", a.real, "the five GenDexGrasp hands on its objects (needs --data or GEOMATCH_DATA)");
  cmd->add_flag("--quick", a.quick, "a minimal run (2 objects, 2 grasps, 1 epoch) that checks the pipeline");
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] { RunDemo(a, *data); });
}

}  // namespace geomatch::app
