// geomatch eval: the physics test (docs/PROTOCOL.md, "Evaluation protocol") over a file of grasps, in
// parallel worker processes, with progress, sharding and merging of shard reports.
//
// Workers are forked processes (core/common/process_pool.h), which keeps every grasp's result
// a function of the grasp alone.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/grasp_assets.h"
#include "app/progress.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/process_pool.h"
#include "core/data/grasp_dataset.h"
#include "core/eval/grasp_eval.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/sim/shake_test.h"

namespace geomatch::app {
namespace {

struct EvalArgs {
  std::string grasps, dataset, hand, out, markdown, shard = "0/1", protocol = "gendexgrasp";
  std::vector<std::string> merge;
  int jobs = 0;
};

using Loaded = GraspAssets;

GraspOutcome Evaluate(const Loaded& l, const GraspEntry& g, int index, const SimOptions& options) {
  const ShakeResult r = RunShakeTest(l.sim.at(g.hand), l.objects.at(g.object), g.q, options);
  GraspOutcome o;
  o.index = index;
  o.hand = g.hand;
  o.object = g.object;
  o.success = r.success;
  o.blew_up = r.blew_up;
  o.failure = r.failure;
  o.displacement = r.displacement;
  o.initial_penetration = r.initial_penetration;
  o.contacts = r.contacts_after_settle;
  o.settle_displacement = r.settle_displacement;
  o.settle_rotation = r.settle_rotation;
  o.seconds = r.seconds;
  o.q = g.q;
  return o;
}

// Runs `indices` over `jobs` forked workers (ProcessPool); results come back as JSON lines.
std::vector<GraspOutcome> RunWorkers(const Loaded& loaded, const std::vector<GraspEntry>& grasps,
                                     const std::vector<int>& indices, int jobs, const SimOptions& options) {
  auto failed = [&](int i, const std::string& why, bool blew_up) {
    GraspOutcome o;
    o.index = i;
    o.hand = grasps[i].hand;
    o.object = grasps[i].object;
    o.blew_up = blew_up;
    o.failure = why;
    o.q = grasps[i].q;
    return o;
  };
  ProcessPool pool(std::max(1, std::min<int>(jobs, indices.size())), [&](const std::string& task) {
    const int i = std::stoi(task);
    try {
      return ToJson(Evaluate(loaded, grasps[i], i, options)).dump();
    } catch (const std::exception& e) {
      return ToJson(failed(i, std::string("evaluation error: ") + e.what(), false)).dump();
    }
  });
  for (int i : indices) pool.Submit(std::to_string(i));
  std::vector<GraspOutcome> outcomes;
  Progress progress("eval", static_cast<int>(indices.size()), "grasps");
  int ok = 0;
  progress.Update(0, "0 held");
  while (auto r = pool.Next()) {
    // A worker that died (a crash inside the physics engine) fails its grasp, loudly.
    outcomes.push_back(r->lost ? failed(std::stoi(r->task), "worker process died (" + r->result + ")", true)
                               : OutcomeFromJson(nlohmann::json::parse(r->result)));
    ok += outcomes.back().success;
    progress.Update(static_cast<int>(outcomes.size()), std::to_string(ok) + " held");
  }
  std::sort(outcomes.begin(), outcomes.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
  return outcomes;
}

// RunWorkers on each distinct grasp of `indices` once. A batch of best-of-k grasps
// (predict/baseline --tries) repeats a pose wherever more tries found nothing better: each
// distinct (hand, object, q) is tested once and its outcome copied, which is exact because a
// grasp's test is a function of the grasp alone.
std::vector<GraspOutcome> RunDistinct(const Loaded& loaded, const std::vector<GraspEntry>& grasps,
                                      const std::vector<int>& indices, int jobs, const SimOptions& options) {
  std::map<std::string, int> first_of;
  std::vector<int> distinct, copies_of(grasps.size(), -1);
  for (int i : indices) {
    const auto [it, fresh] = first_of.emplace(PoseKey(grasps[i]), i);
    if (fresh) distinct.push_back(i);
    copies_of[i] = it->second;
  }
  if (distinct.size() < indices.size()) {
    std::cerr << "eval: " << indices.size() - distinct.size() << " grasps repeat an earlier pose; each pose is tested once\n";
  }
  const auto tested = RunWorkers(loaded, grasps, distinct, jobs, options);
  std::map<int, const GraspOutcome*> by_index;
  for (const GraspOutcome& o : tested) by_index[o.index] = &o;
  std::vector<GraspOutcome> outcomes;
  for (int i : indices) {
    outcomes.push_back(*by_index.at(copies_of[i]));
    outcomes.back().index = i;
    if (copies_of[i] != i) outcomes.back().seconds = 0;  // no physics ran for the copy
  }
  return outcomes;
}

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

// The merged outcomes must be the whole batch: one identity, every index from 0 to size - 1.
void CheckCoverage(const nlohmann::json& batch, const std::map<int, std::string>& seen) {
  const int size = JsonInteger<int>(batch.at("size"));
  std::vector<int> missing;
  for (int i = 0; i < size; ++i) {
    if (!seen.count(i)) missing.push_back(i);
  }
  if (missing.empty() && static_cast<int>(seen.size()) == size) return;
  std::string list;
  for (size_t k = 0; k < std::min<size_t>(missing.size(), 5); ++k) list += (k ? ", " : "") + std::to_string(missing[k]);
  throw Error("eval --merge: the shards hold " + std::to_string(seen.size()) + " of the batch's " + std::to_string(size) +
              " grasps (" + batch.at("source").get<std::string>() + "); missing grasp" + (missing.size() > 1 ? "s " : " ") +
              list + (missing.size() > 5 ? ", ..." : "") + ": merge every shard, and only shards of that batch");
}

void WriteReports(const EvalArgs& a, const std::vector<GraspOutcome>& outcomes, const std::string& shard,
                  const nlohmann::json& batch) {
  nlohmann::json report = ReportJson(outcomes, shard);
  report["batch"] = batch;
  report["shake_test_revision"] = kShakeTestRevision;
  report["shake_test_protocol"] = a.protocol;
  WriteJsonFileAtomically(a.out, report);
  std::filesystem::path md = a.markdown;
  if (md.empty()) md = std::filesystem::path(a.out).replace_extension(".md");
  const std::string text = "Physics test: the " + a.protocol + " protocol (shake test revision " +
                           std::to_string(kShakeTestRevision) + ", docs/PROTOCOL.md).\n\n" + ReportMarkdown(outcomes);
  WriteTextAtomically(md, text);
  std::cout << text << "report -> " << a.out << ", " << md.string() << "\n";
}

void RunEval(const EvalArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);  // before any physics: a path that cannot be written fails now
  if (!a.markdown.empty()) PrepareOutput(a.markdown);
  if (!a.merge.empty()) {
    std::vector<GraspOutcome> all;
    std::map<int, std::string> seen;
    nlohmann::json batch;
    for (const std::string& file : a.merge) {
      const nlohmann::json report = ReadJsonFile(file);
      std::vector<GraspOutcome> outcomes = ReportOutcomes(report, file);  // checks it is a report
      // Every shard of one batch: the same grasps file (by content) and size.
      if (!report.contains("batch") || !report["batch"].is_object() || !report["batch"].contains("id") ||
          !report["batch"].contains("size")) {
        ThrowFileError(file, "records no batch identity (an older build, or not a shard report): re-run that shard");
      }
      if (batch.is_null()) {
        batch = report["batch"];
      } else if (report["batch"]["id"] != batch["id"] || report["batch"]["size"] != batch["size"]) {
        ThrowFileError(file, "is a shard of another batch (" + report["batch"].value("source", std::string("?")) + ", " +
                                 report["batch"]["size"].dump() + " grasps) than " + a.merge.front() + " (" +
                                 batch.value("source", std::string("?")) + ", " + batch["size"].dump() + " grasps)");
      }
      // Shards of one batch come from one build: a report from another revision of the test
      // (or from before revisions were recorded) would mix two verdicts in one table.
      const int revision = report.value("shake_test_revision", 0);
      if (revision != kShakeTestRevision) {
        ThrowFileError(file, (revision == 0 ? std::string("records no shake test revision (an older build)")
                                            : "was made by shake test revision " + std::to_string(revision)) +
                                 "; this build runs revision " + std::to_string(kShakeTestRevision) + ": re-run that shard");
      }
      // Nor may shards of two protocols mix (reports before the protocol was recorded ran the paper's).
      const std::string protocol = report.value("shake_test_protocol", "gendexgrasp");
      if (protocol != a.protocol) {
        ThrowFileError(file, "was made with --protocol " + protocol + ", not " + a.protocol +
                                 " (merge shards of one protocol, and say which with --protocol)");
      }
      for (GraspOutcome& o : outcomes) {
        if (seen.count(o.index)) ThrowFileError(file, "grasp " + std::to_string(o.index) + " is also in " + seen[o.index]);
        seen[o.index] = file;
        all.push_back(std::move(o));
      }
    }
    CheckCoverage(batch, seen);
    std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.index < y.index; });
    WriteReports(a, all, "merged from " + std::to_string(a.merge.size()) + " reports", batch);
    return;
  }
  if (a.grasps.empty() && a.dataset.empty()) throw Error("eval needs --grasps or --dataset (or --merge reports...)");
  const auto [shard_i, shard_n] = ParseShard(a.shard);
  const std::vector<GraspEntry> grasps = a.dataset.empty() ? ReadGrasps(a.grasps) : DatasetGrasps(a.dataset, a.hand);
  Loaded loaded;
  std::vector<int> indices;
  for (size_t i = 0; i < grasps.size(); ++i) {
    const GraspEntry& g = grasps[i];
    if (static_cast<int>(i % shard_n) != shard_i) continue;
    indices.push_back(static_cast<int>(i));
    LoadGraspAssets(g, static_cast<int>(i), a.dataset.empty() ? a.grasps : a.dataset, a.dataset.empty(), root, &loaded);
  }
  const int jobs = a.jobs > 0 ? a.jobs : DefaultJobs();
  std::cerr << "eval: " << indices.size() << " of " << grasps.size() << " grasps (shard " << a.shard << ") on "
            << std::min<int>(jobs, indices.size()) << " worker(s)\n";
  const auto outcomes = RunDistinct(loaded, grasps, indices, jobs, ProtocolOptions(ParseProtocol(a.protocol)));
  WriteReports(a, outcomes, a.shard, BatchIdentity(grasps, a.dataset.empty() ? a.grasps : a.dataset));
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
  cmd->add_option("-o,--out", a.out, "report JSON")->required();
  cmd->callback([data] { RunEval(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
