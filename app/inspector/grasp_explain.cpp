#include "app/inspector/grasp_explain.h"

#include <cmath>
#include <cstdio>

#include "core/common/error.h"
#include "core/sim/shake.h"

namespace geomatch::app {
namespace {

std::string Format(const char* format, auto... args) {
  char text[320];
  std::snprintf(text, sizeof text, format, args...);
  return text;
}

// The largest finite motion of the six windows and which one it was.
std::pair<double, int> LargestMotion(const GraspOutcome& o) {
  double most = 0;
  int at = -1;
  for (int k = 0; k < 6; ++k) {
    if (std::isfinite(o.displacement[k]) && o.displacement[k] >= most) most = o.displacement[k], at = k;
  }
  return {most, at};
}

std::string Verdict(const GraspOutcome& o, const SimOptions& s) {
  const bool gravity = s.protocol == Protocol::kGravity;
  const char* window = gravity ? "gravity trial along" : "push along";
  if (o.cause == "penetration") {
    const Eigen::Vector3d p = 1000 * o.deepest_point;
    return Format("Failed the penetration gate: the hand starts %.1f mm inside the object (limit %.1f mm), deepest "
                  "at (%.1f, %.1f, %.1f) mm.",
                  1000 * o.initial_penetration, 1000 * s.max_initial_penetration, p.x(), p.y(), p.z());
  }
  if (o.cause == "push" && o.lost_at >= 0) {
    return Format("Lost during the push along %s: the object moved %.1f cm in that window (limit %.1f cm).",
                  kPushNames[o.lost_at], 100 * o.displacement[o.lost_at], 100 * s.success_displacement);
  }
  if (o.cause == "trial" && o.lost_at >= 0) {
    return Format("Lost under gravity along %s: no contact was left at the trial's end; the object moved %.1f cm.",
                  kPushNames[o.lost_at], 100 * o.displacement[o.lost_at]);
  }
  if (o.cause == "blow-up" || o.blew_up) {
    int at = -1;
    for (int k = 5; k >= 0; --k) at = std::isfinite(o.displacement[k]) ? at : k;
    std::string where = at >= 0 ? std::string(" during the ") + window + " " + kPushNames[at] : "";
    return Format("The simulation blew up%s (the object faster than %.1f m/s or over %.2f m from its start): a "
                  "numerical failure, not a verdict on the grasp.",
                  where.c_str(), s.blow_up_speed, s.blow_up_distance);
  }
  if (o.cause == "error") return "The test stopped with an error: " + o.failure;
  if (!o.success) return "Failed: " + o.failure;
  const auto [most, at] = LargestMotion(o);
  std::string held = at < 0 ? std::string("Held.")
                            : Format("Held: the largest motion was %.2f cm (%s %s).", 100 * most, window, kPushNames[at]);
  // A held grasp that tipped the object over while settling held by luck.
  if (!gravity && (o.settle_displacement > 0.01 || o.settle_rotation > 15 * M_PI / 180)) {
    held += Format(" While settling the object moved %.1f mm and turned %.0f deg first.", 1000 * o.settle_displacement,
                   o.settle_rotation * 180 / M_PI);
  }
  return held;
}

}  // namespace

std::vector<std::string> ExplainOutcome(const GraspOutcome& o, const SimOptions& s) {
  std::vector<std::string> lines = {Verdict(o, s)};
  if (o.cause == "push" || o.cause == "trial") {
    const auto [most, at] = LargestMotion(o);
    const bool elsewhere = at >= 0 && o.lost_at >= 0 && most > o.displacement[o.lost_at] + 1e-3;
    if (elsewhere) lines.push_back(Format("(It moved most, %.1f cm, along %s.)", 100 * most, kPushNames[at]));
  }
  // The settle comes before every push: an object that slid or tipped there started elsewhere.
  const bool settled_far = o.settle_displacement > 0.01 || o.settle_rotation > 15 * M_PI / 180;
  if (!o.success && s.protocol == Protocol::kGenDexGrasp && o.cause != "penetration" && settled_far) {
    lines.push_back(Format("While settling, before the pushes, the object moved %.1f mm and turned %.0f deg.",
                           1000 * o.settle_displacement, o.settle_rotation * 180 / M_PI));
  }
  if (o.epsilon) {
    lines.push_back(Format("Quality: epsilon %.4f, volume %.3g from %d contact(s)%s.", *o.epsilon, o.volume.value_or(0),
                           o.quality_contacts, *o.epsilon > 0 ? "" : " (no force closure)"));
  }
  if (o.trials_count > 0) {
    lines.push_back(Format("Success probability %.2f: %d of %d perturbed trials held.",
                           double(o.trials_held) / o.trials_count, o.trials_held, o.trials_count));
  }
  return lines;
}

SimOptions TestOptions(const std::string& protocol, const std::string& engine, const std::vector<std::string>& settings) {
  SimOptions options = ProtocolOptions(ParseProtocol(protocol), ParseEngine(engine));
  for (const std::string& kv : settings) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw Error("the report's setting '" + kv + "' is not key=value");
    SetOption(options, kv.substr(0, eq), kv.substr(eq + 1));
  }
  return options;
}

}  // namespace geomatch::app
