#pragma once
// Batch evaluation of grasps (docs/PROTOCOL.md, "Evaluation protocol" and "Metrics"): per-grasp
// results, success and diversity per hand and object, JSON and Markdown reports. The grasps
// file they evaluate is core/formats/grasps_file.h.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/formats/grasps_file.h"

namespace geomatch {

struct GraspOutcome {
  int index = 0;  // position in the grasps file (kept through shards and merges)
  std::string hand, object;
  bool success = false, blew_up = false;
  std::string failure;
  std::array<double, 6> displacement{};
  double initial_penetration = 0;
  int contacts = 0;
  // How far the object moved (m) and turned (rad) before the pushes (kGenDexGrasp's settle; 0 for
  // kGravity, which has none): a "held" grasp that tipped the object over is a lucky one.
  double settle_displacement = 0, settle_rotation = 0;
  double seconds = 0;
  Eigen::VectorXd q;  // the evaluated pose (for diversity)
};
// Held grasps that moved the object more than this, or turned it more, during the settle.
inline constexpr double kSettleMoveWarn = 0.01;                 // m
inline constexpr double kSettleTurnWarn = 15 * 3.14159265358979 / 180;  // rad
nlohmann::json ToJson(const GraspOutcome& o);
GraspOutcome OutcomeFromJson(const nlohmann::json& j);

struct HandSummary {
  int grasps = 0, successes = 0, blow_ups = 0;
  double success_rate = 0;        // percent
  double diversity_object = 0;    // (a) rad: per object, population std per joint, mean over joints then objects
  double diversity_pooled = 0;    // (b) rad: all successful grasps of the hand, sample std of all joint values
  double mean_penetration = 0;    // m, over all grasps
  std::map<std::string, std::pair<int, int>> per_object;  // object -> (successes, grasps)
};
// Summaries per hand; `num_joints` gives each hand's DOF count (q = 9 + DOF values).
std::map<std::string, HandSummary> Summarise(const std::vector<GraspOutcome>& outcomes);

// The Wilson score interval of a success rate: successes of n trials, at z standard normal
// quantiles (1.96: 95%). Fractions in [0, 1]; {0, 1} for n = 0.
struct RateInterval {
  double low = 0, high = 1;
};
RateInterval WilsonInterval(int successes, int n, double z = 1.959964);

nlohmann::json ReportJson(const std::vector<GraspOutcome>& outcomes, const std::string& shard);
// A Markdown table laid out like the paper's Table 1 (success %, diversity (a) / (b)), plus a
// per-object table.
std::string ReportMarkdown(const std::vector<GraspOutcome>& outcomes);
// Reads the grasp outcomes of a report (for merging shards).
std::vector<GraspOutcome> ReadReportOutcomes(const std::filesystem::path& path);
// The same from a report already parsed; `path` names it in errors.
std::vector<GraspOutcome> ReportOutcomes(const nlohmann::json& report, const std::filesystem::path& path);

}  // namespace geomatch
