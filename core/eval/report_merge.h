#pragma once
// What may be read together: shard reports merged into one (eval --merge), and a report checked
// against the grasps it claims to be of (dataset from-grasps). Every refusal is a
// geomatch::Error naming the file and saying what to do.
#include <filesystem>
#include <string>
#include <vector>

#include "core/formats/report_file.h"

namespace geomatch {

// The shards of one batch as one report: the same batch identity, shake-test revision, protocol,
// engine and engine revision, and trial settings in every shard (the revision and engine
// revision also equal this build's); each grasp index once, all of 0 .. size - 1.
EvalReport MergeReports(const std::vector<std::filesystem::path>& files, const std::string& protocol,
                        const std::string& engine);

// Throws unless `report` (read from `report_file`) holds every grasp of the batch `batch` (made
// from `grasps_file`) once.
void CheckReportCoversBatch(const EvalReport& report, const BatchId& batch, const std::filesystem::path& report_file,
                            const std::string& grasps_file);

}  // namespace geomatch
