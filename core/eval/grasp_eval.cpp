#include "core/eval/grasp_eval.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/rng.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

}  // namespace

std::map<std::string, HandSummary> Summarise(const std::vector<GraspOutcome>& outcomes) {
  std::map<std::string, HandSummary> out;
  std::map<std::string, std::map<std::string, std::vector<Eigen::VectorXd>>> good;  // hand -> object -> joints
  std::map<std::string, double> penetration;
  std::map<std::string, std::vector<double>> p_hats;
  for (const GraspOutcome& o : outcomes) {
    HandSummary& h = out[o.hand];
    ++h.grasps;
    if (!o.success) ++h.causes[o.cause.empty() ? std::string("unknown") : o.cause];
    if (o.trials_count > 0) p_hats[o.hand].push_back(static_cast<double>(o.trials_held) / o.trials_count);
    if (o.epsilon) {
      ++h.with_quality;
      h.mean_epsilon += *o.epsilon;
      h.mean_volume += o.volume.value_or(0);
    }
    h.successes += o.success;
    h.blow_ups += o.blew_up;
    auto& po = h.per_object[o.object];
    po.first += o.success;
    ++po.second;
    penetration[o.hand] += o.initial_penetration;
    if (o.success && o.q.size() > kPoseJoints) good[o.hand][o.object].push_back(o.q.tail(o.q.size() - kPoseJoints));
  }
  for (auto& [name, h] : out) {
    h.success_rate = 100.0 * h.successes / h.grasps;
    if (h.with_quality > 0) {
      h.mean_epsilon /= h.with_quality;
      h.mean_volume /= h.with_quality;
    }
    if (!p_hats[name].empty()) {
      const MeanInterval p = BootstrapMean(p_hats[name]);
      h.with_trials = static_cast<int>(p_hats[name].size());
      h.mean_p = p.mean;
      h.p_low = p.low;
      h.p_high = p.high;
    }
    h.mean_penetration = penetration[name] / h.grasps;
    // (a) per object: population std of each joint, mean over joints, then over objects.
    std::vector<double> per_object;
    std::vector<double> pooled;
    for (const auto& [object, qs] : good[name]) {
      const int dof = static_cast<int>(qs[0].size());
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(dof), sq = Eigen::VectorXd::Zero(dof);
      for (const auto& q : qs) mean += q;
      mean /= qs.size();
      for (const auto& q : qs) sq += (q - mean).cwiseAbs2();
      per_object.push_back((sq / qs.size()).cwiseSqrt().mean());
      for (const auto& q : qs) pooled.insert(pooled.end(), q.data(), q.data() + q.size());
    }
    h.diversity_object = Mean(per_object);
    // (b) pooled: sample std of every joint value of every successful grasp of the hand.
    if (pooled.size() > 1) {
      const double m = Mean(pooled);
      double ss = 0;
      for (double x : pooled) ss += (x - m) * (x - m);
      h.diversity_pooled = std::sqrt(ss / (pooled.size() - 1));
    }
  }
  return out;
}

std::map<std::string, std::map<std::string, HandSummary>> SummariseByMethod(const std::vector<GraspOutcome>& outcomes) {
  std::map<std::string, std::vector<GraspOutcome>> by_method;
  for (const GraspOutcome& o : outcomes) by_method[o.method].push_back(o);
  std::map<std::string, std::map<std::string, HandSummary>> out;
  for (const auto& [method, list] : by_method) out[method] = Summarise(list);
  return out;
}

MeanInterval BootstrapMean(const std::vector<double>& values, int resamples, uint64_t seed) {
  MeanInterval m;
  if (values.empty()) return m;
  for (double v : values) m.mean += v;
  m.mean /= values.size();
  m.low = m.high = m.mean;
  if (values.size() < 2 || resamples < 2) return m;
  Rng rng(seed);
  std::vector<double> means(resamples);
  const int n = static_cast<int>(values.size());
  for (double& mean : means) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += values[rng.UniformInt(n)];
    mean = sum / n;
  }
  std::sort(means.begin(), means.end());
  // The 2.5th and 97.5th percentiles, by the nearest-rank rule.
  m.low = means[static_cast<size_t>(std::floor(0.025 * (resamples - 1)))];
  m.high = means[static_cast<size_t>(std::ceil(0.975 * (resamples - 1)))];
  return m;
}

nlohmann::json HandsSummaryJson(const std::vector<GraspOutcome>& outcomes) {
  nlohmann::json hands = nlohmann::json::object();
  for (const auto& [name, h] : Summarise(outcomes)) {
    nlohmann::json objects = nlohmann::json::object();
    for (const auto& [object, c] : h.per_object) {
      objects[object] = {{"successes", c.first}, {"grasps", c.second}, {"success_rate", 100.0 * c.first / c.second}};
    }
    hands[name] = {{"grasps", h.grasps},
                   {"successes", h.successes},
                   {"blow_ups", h.blow_ups},
                   {"success_rate", h.success_rate},
                   {"diversity_per_object_rad", h.diversity_object},
                   {"diversity_pooled_rad", h.diversity_pooled},
                   {"mean_initial_penetration_m", h.mean_penetration},
                   {"failure_causes", h.causes},
                   {"objects", objects}};
    if (h.with_trials > 0) {
      hands[name]["success_probability"] = {{"grasps", h.with_trials}, {"mean", h.mean_p}, {"low", h.p_low}, {"high", h.p_high},
                                            {"interval", "95% bootstrap over grasps, 1000 resamples, seed 1"}};
    }
    if (h.with_quality > 0) hands[name]["quality"] = {{"mean_epsilon", h.mean_epsilon}, {"mean_volume", h.mean_volume}};
  }
  return hands;
}

namespace {

// Per method and hand: held, why the others failed, the success probability and the quality.
std::string MethodTable(const std::vector<GraspOutcome>& outcomes) {
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md << "| method | hand | held | failure causes | success probability, mean [95% CI] | mean epsilon | mean volume |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& [method, hands] : SummariseByMethod(outcomes)) {
    for (const auto& [hand, h] : hands) {
      std::string causes;
      for (const auto& [cause, n] : h.causes) causes += (causes.empty() ? "" : ", ") + cause + " " + std::to_string(n);
      md << "| " << (method.empty() ? "-" : method) << " | " << hand << " | " << h.successes << "/" << h.grasps << " | "
         << (causes.empty() ? "-" : causes) << " | ";
      md.precision(2);
      if (h.with_trials > 0) {
        md << h.mean_p << " [" << h.p_low << ", " << h.p_high << "] (" << h.with_trials << ")";
      } else {
        md << "-";
      }
      md << " | ";
      md.precision(4);
      if (h.with_quality > 0) {
        md << h.mean_epsilon << " | " << std::scientific << h.mean_volume << std::fixed;
      } else {
        md << "- | -";
      }
      md << " |\n";
    }
  }
  md << "\nFailure causes: penetration (the hand starts over 1 cm inside), push (a push moved the object 2 cm), "
        "trial (a gravity trial lost it), blow-up, error. Success probability: the share of perturbed copies of each "
        "grasp that held (eval --trials). Epsilon and volume: docs/PROTOCOL.md, \"Grasp quality\".\n\n";
  return md.str();
}

}  // namespace

std::string ReportMarkdown(const std::vector<GraspOutcome>& outcomes) {
  const auto summary = Summarise(outcomes);
  std::ostringstream md;
  md.setf(std::ios::fixed);
  md << "| method |";
  for (const auto& [name, h] : summary) md << " " << name << " |";
  md << " mean | diversity (a) / (b), rad |\n|---|";
  for (size_t i = 0; i < summary.size(); ++i) md << "---|";
  md << "---|---|\n| this run |";
  double mean = 0;
  std::string div;
  for (const auto& [name, h] : summary) {
    md.precision(2);
    md << " " << h.success_rate << " |";
    mean += h.success_rate / summary.size();
    std::ostringstream d;
    d.setf(std::ios::fixed);
    d.precision(3);
    d << (div.empty() ? "" : " · ") << name << " " << h.diversity_object << " / " << h.diversity_pooled;
    div += d.str();
  }
  md.precision(2);
  md << " " << mean << " | " << div << " |\n\n";
  md << "Success in %, " << outcomes.size() << " grasps. Diversity (a): per object, population std per joint, "
     << "averaged over joints then objects; (b): pooled over a hand's objects, sample std of all joint values.\n\n";
  // The settle's distribution over held grasps: which "held" verdicts came after the object
  // slid or tipped into a wedged position.
  int held = 0, moved = 0, turned = 0, either = 0;
  std::vector<double> moves, turns;
  for (const GraspOutcome& o : outcomes) {
    if (!o.success) continue;
    ++held;
    moves.push_back(o.settle_displacement);
    turns.push_back(o.settle_rotation);
    moved += o.settle_displacement > kSettleMoveWarn;
    turned += o.settle_rotation > kSettleTurnWarn;
    either += o.settle_displacement > kSettleMoveWarn || o.settle_rotation > kSettleTurnWarn;
  }
  if (held > 0) {
    auto quantile = [](std::vector<double> v, double f) {
      std::sort(v.begin(), v.end());
      return v[std::min(v.size() - 1, static_cast<size_t>(f * (v.size() - 1) + 0.5))];
    };
    md.precision(1);
    md << "Settle (before the pushes), over the " << held << " held grasps: the object moved median "
       << 1000 * quantile(moves, 0.5) << " mm (90th percentile " << 1000 * quantile(moves, 0.9) << " mm) and turned median "
       << quantile(turns, 0.5) * 180 / M_PI << " deg (90th percentile " << quantile(turns, 0.9) * 180 / M_PI << " deg); "
       << either << " of " << held << " moved more than 1 cm (" << moved << ") or turned more than 15 deg (" << turned
       << ").\n\n";
  }
  md << MethodTable(outcomes);
  md << "| hand | object | success | grasps |\n|---|---|---|---|\n";
  for (const auto& [name, h] : summary) {
    for (const auto& [object, c] : h.per_object) {
      md << "| " << name << " | " << object << " | " << c.first << " | " << c.second << " |\n";
    }
  }
  return md.str();
}

RateInterval WilsonInterval(int successes, int n, double z) {
  if (n < 0 || successes < 0 || successes > n) {
    throw Error("a success rate needs 0 <= successes <= trials (got " + std::to_string(successes) + " of " +
                std::to_string(n) + ")");
  }
  if (n == 0) return {};
  const double p = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace geomatch
