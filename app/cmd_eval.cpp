// geomatch eval: the physics test (docs/PROTOCOL.md, "Evaluation protocol") over a file of grasps
// or a data set's kept grasps, in parallel worker processes (core/eval/shake_batch.h), with
// progress, sharding, a success probability from perturbed trials, and merging of shard reports.
#include <iostream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/progress.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/grasp_eval.h"
#include "core/eval/report_merge.h"
#include "core/eval/shake_batch.h"
#include "core/hand/hand_ref.h"

namespace geomatch::app {
namespace {

struct EvalArgs {
  std::string grasps, dataset, hand, out, markdown, shard = "0/1", protocol = "gendexgrasp", engine = "ode";
  std::vector<std::string> merge, set;
  int jobs = 0, trials = 0;
  uint64_t trial_seed = 0;
};

// The kept grasps of a data set (of one hand, if given), objects by the name they were made from.
std::vector<GraspEntry> DatasetGrasps(const std::string& dir, const std::string& hand) {
  const GraspDataset dataset = GraspDataset::Open(dir);
  std::vector<GraspEntry> grasps;
  for (const GraspRecord& r : dataset.records()) {
    if (!r.kept || (!hand.empty() && r.hand != hand)) continue;
    GraspEntry g;
    const std::string& source = dataset.manifest().hands.at(r.hand).source;  // a URDF hand's path
    g.hand = source.empty() ? r.hand : ResolveHandRef(source, std::filesystem::path(dir) / "manifest.json");
    g.object = dataset.manifest().objects.at(r.object).source;
    g.q = r.q;
    grasps.push_back(std::move(g));
  }
  if (grasps.empty()) ThrowFileError(dir, "has no kept grasps" + (hand.empty() ? std::string() : " of hand '" + hand + "'"));
  return grasps;
}

void WriteReports(const EvalArgs& a, EvalReport report) {
  report.summary = HandsSummaryJson(report.grasps);
  WriteReport(a.out, report);
  std::filesystem::path md = a.markdown;
  if (md.empty()) md = std::filesystem::path(a.out).replace_extension(".md");
  const std::string text = "Physics test: the " + report.protocol + " protocol on " + report.engine + " (shake test revision " +
                           std::to_string(report.shake_test_revision) + ", engine revision " +
                           std::to_string(report.engine_revision) + ", docs/PROTOCOL.md)" +
                           (report.settings.empty() ? std::string() : ", with " + JoinList(report.settings)) + ".\n\n" +
                           ReportMarkdown(report.grasps);
  WriteTextAtomically(md, text);
  std::cout << text << "report -> " << a.out << ", " << md.string() << "\n";
}

void RunEval(const EvalArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);  // before any physics: a path that cannot be written fails now
  if (!a.markdown.empty()) PrepareOutput(a.markdown);
  if (!a.merge.empty()) {
    WriteReports(a, MergeReports(std::vector<std::filesystem::path>(a.merge.begin(), a.merge.end()), a.protocol, a.engine));
    return;
  }
  if (a.grasps.empty() && a.dataset.empty()) throw Error("eval needs --grasps or --dataset (or --merge reports...)");
  const auto [shard_i, shard_n] = ParseShard(a.shard);
  const std::string source = a.dataset.empty() ? a.grasps : a.dataset;
  const std::vector<GraspEntry> grasps = a.dataset.empty() ? ReadGrasps(a.grasps) : DatasetGrasps(a.dataset, a.hand);
  BatchOptions options;
  options.sim = ProtocolOptions(ParseProtocol(a.protocol), ParseEngine(a.engine));
  for (const std::string& kv : a.set) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set needs key=value, got '" + kv + "'");
    SetOption(options.sim, kv.substr(0, eq), kv.substr(eq + 1));
  }
  options.jobs = a.jobs > 0 ? a.jobs : DefaultJobs();
  if (a.trials > 0) options.trials = DefaultTrials(a.trials, a.trial_seed);
  GraspAssets assets;
  std::vector<int> indices;
  for (size_t i = 0; i < grasps.size(); ++i) {
    if (static_cast<int>(i % shard_n) != shard_i) continue;
    indices.push_back(static_cast<int>(i));
    LoadGraspAssets(grasps[i], static_cast<int>(i), source, a.dataset.empty(), root, options.sim.engine, &assets);
  }
  std::cerr << "eval: " << indices.size() << " of " << grasps.size() << " grasps (shard " << a.shard << ") on "
            << std::min<int>(options.jobs, indices.size()) << " worker(s), " << a.engine
            << (a.trials ? ", " + std::to_string(a.trials) + " perturbed trials each" : std::string()) << "\n";
  Progress progress("eval", static_cast<int>(indices.size()), "grasps");
  options.started = [&](int distinct) {
    if (distinct < static_cast<int>(indices.size())) {
      std::cerr << "eval: " << indices.size() - distinct << " grasps repeat an earlier pose; each pose is tested once\n";
    }
    progress.SetTotal(distinct);
    progress.Update(0, "0 held");
  };
  options.progress = [&](int done, int held) { progress.Update(done, std::to_string(held) + " held"); };
  EvalReport report;
  report.shard = a.shard;
  report.batch = MakeBatchId(grasps, source);
  report.shake_test_revision = kShakeTestRevision;
  report.protocol = a.protocol;
  report.engine = a.engine;
  report.engine_revision = EngineRevision(options.sim.engine);
  report.trials = options.trials;
  report.settings = a.set;
  report.quality = QualityConventions(options.sim);
  report.grasps = RunShakeBatch(assets, grasps, indices, options);
  WriteReports(a, std::move(report));
}

}  // namespace

void AddEvalCommand(CLI::App& app) {
  static EvalArgs a;
  auto* cmd = app.add_subcommand("eval", "physics shake test of many grasps: success, diversity, penetration");
  std::string* data = AddDataOption(cmd);
  auto* grasps = cmd->add_option("--grasps", a.grasps, "grasps JSON {\"grasps\": [{hand, object, q}, ...]}");
  auto* dataset = cmd->add_option("--dataset", a.dataset, "a data set from `geomatch synth`: re-test its kept grasps")
                      ->excludes(grasps);
  cmd->add_option("--hand", a.hand, "with --dataset: this hand's grasps only")->needs(dataset);
  cmd->add_option("-j,--jobs", a.jobs, "worker processes (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", a.shard, "evaluate grasps i, i+N, ... only (split a batch across machines)")
      ->capture_default_str();
  cmd->add_option("--merge", a.merge, "merge shard reports instead of evaluating")->excludes(grasps);
  cmd->add_option("--markdown", a.markdown, "Markdown table (default: --out with .md)");
  AddProtocolOption(cmd, &a.protocol,
                    "physics test: gendexgrasp (the paper's pushes, the default) or gravity (DexGraspNet's six gravity "
                    "trials); see docs/PROTOCOL.md");
  AddEngineOption(cmd, &a.engine);
  cmd->add_option("--trials", a.trials,
                  "also test each grasp N times from poses perturbed by up to 5 mm and 5 degrees (Get a Grip's noise): "
                  "its success probability is the share that hold (the verdict stays the unperturbed run's)")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--trial-seed", a.trial_seed, "seed of the trials' perturbations")->capture_default_str();
  cmd->add_option("--set", a.set,
                  "key=value: one number of the test away from the protocol's table, for a sensitivity study (the "
                  "report records it; docs/PROTOCOL.md lists the keys)");
  cmd->add_option("-o,--out", a.out, "report JSON")->required();
  cmd->callback([data] { RunEval(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
