#include "core/eval/grasp_eval.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/common/json_io.h"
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
  for (const GraspOutcome& o : outcomes) {
    HandSummary& h = out[o.hand];
    ++h.grasps;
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
                   {"objects", objects}};
  }
  return hands;
}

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
