#pragma once
// Why a grasp failed (or how it held), in words, from its eval record: the penetration gate with
// its depth and where, the push or gravity trial that lost the object and how far it moved, or a
// blow-up; then its quality and success probability when known.
#include <string>
#include <vector>

#include "core/formats/report_file.h"
#include "core/sim/sim_options.h"

namespace geomatch::app {

// One sentence per line: the verdict first, then quality and probability where the record has
// them. `options` is the test the record comes from (its limits are quoted).
std::vector<std::string> ExplainOutcome(const GraspOutcome& outcome, const SimOptions& options);

// The test a report was made with: its protocol on `engine`, its --set numbers ("key=value")
// applied. Throws geomatch::Error for a protocol, engine or setting this build does not know.
SimOptions TestOptions(const std::string& protocol, const std::string& engine, const std::vector<std::string>& settings);

}  // namespace geomatch::app
