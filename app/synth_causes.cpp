#include "app/synth_causes.h"

#include <algorithm>

namespace geomatch::app {
namespace {

bool StartsWith(const std::string& text, const std::string& prefix) {
  return text.rfind(prefix, 0) == 0;
}

}  // namespace

std::string RejectionCause(const GraspRecord& record) {
  if (record.kept) return "";
  if (record.metrics.is_object() && record.metrics.contains("cause") &&
      record.metrics["cause"].is_string()) {
    const std::string cause = record.metrics["cause"];
    if (!cause.empty()) return cause;
  }
  const std::string& r = record.rejection;
  if (StartsWith(r, "contact")) return "contact off the surface";
  if (StartsWith(r, "hand ")) return "hand inside the object";
  if (StartsWith(r, "links overlap")) {
    // "links overlap 4.6 mm (a / b)" names the pair; older records do not.
    const size_t open = r.find('('), close = r.rfind(')');
    if (open != std::string::npos && close != std::string::npos && close > open) {
      return "links overlap: " + r.substr(open + 1, close - open - 1);
    }
    return "links overlap";
  }
  if (StartsWith(r, "shake test")) return "shake test";
  if (StartsWith(r, "worker process died")) return "worker died";
  if (StartsWith(r, "synthesis error")) return "synthesis error";
  return r.empty() ? "unknown" : r;
}

std::vector<std::pair<std::string, int>> Ranked(const CauseCounts& counts) {
  std::vector<std::pair<std::string, int>> out(counts.begin(), counts.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& x, const auto& y) { return x.second > y.second; });
  return out;
}

std::string DescribeCauses(const CauseCounts& counts, size_t most) {
  std::string text;
  const auto ranked = Ranked(counts);
  for (size_t i = 0; i < ranked.size() && i < most; ++i) {
    text += (i ? ", " : "") + std::to_string(ranked[i].second) + " " + ranked[i].first;
  }
  if (ranked.size() > most) text += ", ...";
  return text;
}

std::string AdviceFor(const std::string& cause) {
  if (StartsWith(cause, "links overlap")) {
    return "if those links touch by design (a linkage, finger bases side by side), disable the "
           "pair with an SRDF <disable_collisions> file passed as --collisions (docs/FORMATS.md); "
           "otherwise check the joint limits and closing direction (hand-info --sweep)";
  }
  if (cause == "contact off the surface") {
    return "the fingers do not reach the objects: check the aperture and the joint limits "
           "(hand-info), and that the keypoints sit on the finger pads";
  }
  if (cause == "hand inside the object") {
    return "the hand ends inside the objects: check the URDF's units (metres) and the palm-centre "
           "keypoint";
  }
  if (StartsWith(cause, "shake test")) {
    return "the grasps slip in the shake test: check which way the joints close (hand-info "
           "--sweep) and the mimic couplings";
  }
  return "see the synth log for the errors";
}

}  // namespace geomatch::app
