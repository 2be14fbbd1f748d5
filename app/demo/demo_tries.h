#pragma once
// The main job's comparison at equal effort (demo --tries): success against the number of tries
// per grasp, for GeoMatch (k AR chains), random contacts + IK (k draws) and approach and close (k
// approaches), each grasp the best-touching of its first k tries (predict/baseline --tries), over
// several training seeds and under each physics protocol, with 95% Wilson intervals; a table and
// PNG curves in the report.
#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/formats/grasps_file.h"

namespace geomatch::app {

namespace fs = std::filesystem;

struct DemoArgs;

struct TriesCurve {
  std::vector<size_t> tries;           // empty: no comparison
  std::vector<uint64_t> seeds;         // training seeds (also predict's and the baselines'); [0] = the main model's
  std::vector<std::string> protocols;  // gendexgrasp, gravity
  // The pose step's ceiling (--ceiling N): N grasps per hand and held-out object that hold under
  // each protocol (synth --protocol P into <out>/truth-P/), their own contacts through the pose
  // step (baseline --method true-contacts) and shake-tested under P: a perfect predictor's one try.
  int ceiling = 0;
  // Appended to the model folders' names: "-n<N>" when trained on N grasps per object (a
  // learning curve's sizes share one output folder, each with its own models).
  std::string model_tag;
  bool enabled() const { return !tries.empty(); }
  fs::path TruthDir(const fs::path& out, const std::string& protocol) const { return out / ("truth-" + protocol); }
  // The model of seeds[i]: the main model for i = 0 (<out>/model<tag>/), else <out>/model<tag>-seed<S>/.
  fs::path ModelDir(const fs::path& out, size_t i) const;
  std::string TriesList() const;  // "1,2,4"
};
// "-n<N>" with --train-per-object N, else "".
std::string ModelTag(const DemoArgs& a);
// From --tries, --seeds and --protocols; throws geomatch::Error for bad values.
TriesCurve MakeTriesCurve(const DemoArgs& a);

// The comparison's methods: key (file names), label, and the command that makes their grasps.
struct CurveMethod {
  std::string key, label;
};
const std::vector<CurveMethod>& CurveMethods();
// The ceiling's key and label in the results and the report (one try only).
extern const CurveMethod kCeilingMethod;

struct RateCount {
  int successes = 0, grasps = 0;
};
// protocol -> method key -> hand ("" = all hands) -> try count -> count; and per seed, pooled
// over hands: protocol -> method -> seed -> try count -> count.
struct CurveResults {
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<int, RateCount>>>> by_hand;
  std::map<std::string, std::map<std::string, std::map<uint64_t, std::map<int, RateCount>>>> by_seed;
};

// Adds one method's shake-test report under one protocol: `grasps` are the entries of the
// grasps file that was tested (each records "tries"), `seed_of` the seed of each, in order.
void AddCurveReport(const std::vector<GraspEntry>& grasps, const fs::path& report, const std::vector<uint64_t>& seed_of,
                    const std::string& method, const std::string& protocol, CurveResults* results);

// The report's section: per protocol a table (rate and interval per hand, method and try
// count), the pooled and per-hand curves as PNG under <out>/tries/, and the comparisons
// spelled out (GeoMatch with k tries against random contacts + IK with k and 2k).
void WriteCurveSection(const fs::path& out, const TriesCurve& curve, const CurveResults& results,
                       const std::vector<std::string>& hands, std::ostringstream& md, std::ostringstream& html);

}  // namespace geomatch::app
