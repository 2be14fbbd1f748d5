#pragma once
// Why synthesis rejected its attempts, counted for synth's summary and onboard's stop message:
// a record's cause ("contact off the surface", "hand inside the object", "links overlap: a / b",
// "shake test: push", ...), tallies of them, and what a user can change for each.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/data/grasp_dataset.h"

namespace geomatch::app {

// The cause of a rejected record: its metrics' "cause" when it has one, else read from the
// rejection text (records written before causes were recorded); "" for a kept record.
std::string RejectionCause(const GraspRecord& record);

// Causes and their counts, the most frequent first (ties by name).
using CauseCounts = std::map<std::string, int>;
std::vector<std::pair<std::string, int>> Ranked(const CauseCounts& counts);
// "18 links overlap: a / b, 6 contact off the surface" (the first `most` causes).
std::string DescribeCauses(const CauseCounts& counts, size_t most = 3);

// One sentence on what to change for `cause`.
std::string AdviceFor(const std::string& cause);

}  // namespace geomatch::app
