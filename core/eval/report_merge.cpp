#include "core/eval/report_merge.h"

#include <algorithm>
#include <map>

#include "core/common/error.h"
#include "core/sim/sim_options.h"

namespace geomatch {
namespace {

// Shards of one batch come from one build and one test: a report of another revision, protocol
// or engine would mix two kinds of verdict in one table.
void CheckSameTest(const EvalReport& r, const std::filesystem::path& file, const std::string& protocol,
                   const std::string& engine) {
  if (r.shake_test_revision != kShakeTestRevision) {
    ThrowFileError(file, (r.shake_test_revision == 0 ? std::string("records no shake test revision (an older build)")
                                                     : "was made by shake test revision " + std::to_string(r.shake_test_revision)) +
                             "; this build runs revision " + std::to_string(kShakeTestRevision) + ": re-run that shard");
  }
  if (r.protocol != protocol) {
    ThrowFileError(file, "was made with --protocol " + r.protocol + ", not " + protocol +
                             " (merge shards of one protocol, and say which with --protocol)");
  }
  if (r.engine != engine) {
    ThrowFileError(file, "was made with --engine " + r.engine + ", not " + engine +
                             " (merge shards of one engine, and say which with --engine)");
  }
  if (r.engine_revision != EngineRevision(ParseEngine(engine))) {
    ThrowFileError(file, "was made by revision " + std::to_string(r.engine_revision) + " of the " + engine +
                             " engine; this build runs revision " + std::to_string(EngineRevision(ParseEngine(engine))) +
                             ": re-run that shard");
  }
}

}  // namespace

EvalReport MergeReports(const std::vector<std::filesystem::path>& files, const std::string& protocol,
                        const std::string& engine) {
  EvalReport merged;
  std::map<int, std::string> seen;
  for (size_t k = 0; k < files.size(); ++k) {
    const std::filesystem::path& file = files[k];
    EvalReport r = ReadReport(file);
    if (r.batch.id.empty()) {
      ThrowFileError(file, "records no batch identity (an older build, or not a shard report): re-run that shard");
    }
    CheckSameTest(r, file, protocol, engine);
    if (k == 0) {
      merged = r;
      merged.grasps.clear();
    } else if (r.batch.id != merged.batch.id || r.batch.size != merged.batch.size) {
      ThrowFileError(file, "is a shard of another batch (" + r.batch.source + ", " + std::to_string(r.batch.size) +
                               " grasps) than " + files.front().string() + " (" + merged.batch.source + ", " +
                               std::to_string(merged.batch.size) + " grasps)");
    } else if (r.trials.count != merged.trials.count || r.trials.seed != merged.trials.seed ||
               r.trials.translation_m != merged.trials.translation_m || r.trials.rotation_rad != merged.trials.rotation_rad) {
      ThrowFileError(file, "has other --trials settings than " + files.front().string() + ": re-run it with the same ones");
    } else if (r.settings != merged.settings) {
      ThrowFileError(file, "was made with other --set values than " + files.front().string());
    }
    for (GraspOutcome& o : r.grasps) {
      if (seen.count(o.index)) ThrowFileError(file, "grasp " + std::to_string(o.index) + " is also in " + seen[o.index]);
      seen[o.index] = file.string();
      merged.grasps.push_back(std::move(o));
    }
  }
  std::vector<int> missing;
  for (int i = 0; i < static_cast<int>(merged.batch.size); ++i) {
    if (!seen.count(i)) missing.push_back(i);
  }
  if (!missing.empty() || seen.size() != merged.batch.size) {
    std::string list;
    for (size_t k = 0; k < std::min<size_t>(missing.size(), 5); ++k) list += (k ? ", " : "") + std::to_string(missing[k]);
    throw Error("eval --merge: the shards hold " + std::to_string(seen.size()) + " of the batch's " +
                std::to_string(merged.batch.size) + " grasps (" + merged.batch.source + "); missing grasp" +
                (missing.size() > 1 ? "s " : " ") + list + (missing.size() > 5 ? ", ..." : "") +
                ": merge every shard, and only shards of that batch");
  }
  std::sort(merged.grasps.begin(), merged.grasps.end(), [](const auto& x, const auto& y) { return x.index < y.index; });
  merged.shard = "merged from " + std::to_string(files.size()) + " reports";
  return merged;
}

void CheckReportCoversBatch(const EvalReport& report, const BatchId& batch, const std::filesystem::path& report_file,
                            const std::string& grasps_file) {
  if (report.batch.id != batch.id) {
    ThrowFileError(report_file, "is not an eval report of " + grasps_file + " (another batch of grasps)");
  }
  std::vector<bool> seen(batch.size, false);
  for (const GraspOutcome& o : report.grasps) {
    if (o.index < 0 || o.index >= static_cast<int>(batch.size) || seen[o.index]) {
      ThrowFileError(report_file, "grasp index " + std::to_string(o.index) + " is out of range or repeated");
    }
    seen[o.index] = true;
  }
  const auto n = std::count(seen.begin(), seen.end(), true);
  if (n != static_cast<long>(batch.size)) {
    ThrowFileError(report_file, "has " + std::to_string(n) + " of the " + std::to_string(batch.size) +
                                    " grasps: merge its shards first (eval --merge)");
  }
}

}  // namespace geomatch
