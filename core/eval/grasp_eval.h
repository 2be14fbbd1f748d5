#pragma once
// What a batch's outcomes add up to (docs/PROTOCOL.md, "Metrics"): success and diversity per
// hand and object, intervals, and the Markdown report. The report file itself is
// core/formats/report_file.h; the batch runner core/eval/shake_batch.h.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/formats/report_file.h"

namespace geomatch {

// Held grasps that moved the object more than this, or turned it more, during the settle.
inline constexpr double kSettleMoveWarn = 0.01;                 // m
inline constexpr double kSettleTurnWarn = 15 * 3.14159265358979 / 180;  // rad

struct HandSummary {
  int grasps = 0, successes = 0, blow_ups = 0;
  double success_rate = 0;        // percent
  double diversity_object = 0;    // (a) rad: per object, population std per joint, mean over joints then objects
  double diversity_pooled = 0;    // (b) rad: all successful grasps of the hand, sample std of all joint values
  double mean_penetration = 0;    // m, over all grasps
  std::map<std::string, std::pair<int, int>> per_object;  // object -> (successes, grasps)
  std::map<std::string, int> causes;  // failure cause ("push", "trial", ...) -> failed grasps
  // Success probability (grasps with trials only): the mean of their p-hat, and its 95%
  // bootstrap interval over grasps (kBootstrapResamples, seeded).
  int with_trials = 0;
  double mean_p = 0, p_low = 0, p_high = 0;
  // Quality (grasps with it only): the means of epsilon and the wrench-space volume.
  int with_quality = 0;
  double mean_epsilon = 0, mean_volume = 0;
};
// Summaries per hand (q = kPoseJoints + DOF values).
std::map<std::string, HandSummary> Summarise(const std::vector<GraspOutcome>& outcomes);
// The same per method (GraspOutcome::method; "" for grasps without one), then per hand.
std::map<std::string, std::map<std::string, HandSummary>> SummariseByMethod(const std::vector<GraspOutcome>& outcomes);

// The 95% percentile bootstrap interval of a mean: `resamples` resamples with replacement, from a
// generator seeded with `seed`. {mean, mean} for fewer than two values.
inline constexpr int kBootstrapResamples = 1000;
struct MeanInterval {
  double mean = 0, low = 0, high = 0;
};
MeanInterval BootstrapMean(const std::vector<double>& values, int resamples = kBootstrapResamples, uint64_t seed = 1);

// The Wilson score interval of a success rate: successes of n trials, at z standard normal
// quantiles (1.96: 95%). Fractions in [0, 1]; {0, 1} for n = 0.
struct RateInterval {
  double low = 0, high = 1;
};
RateInterval WilsonInterval(int successes, int n, double z = 1.959964);

// The report's per-hand summary ("hands": success, diversity, penetration, per object).
nlohmann::json HandsSummaryJson(const std::vector<GraspOutcome>& outcomes);
// A Markdown table laid out like the paper's Table 1 (success %, diversity (a) / (b)), plus a
// per-object table.
std::string ReportMarkdown(const std::vector<GraspOutcome>& outcomes);
}  // namespace geomatch
