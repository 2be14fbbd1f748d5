#include "core/model/predict.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "core/common/error.h"
#include "core/common/rng.h"

namespace geomatch {

namespace {

// Logits of vertices out of the hand's reach from the contacts chosen so far (those flagged as
// contacts: the nearest object point of a keypoint that does not touch says nothing about where
// the hand is) go to -inf, unless that would leave none.
bool MaskUnreachable(const PredictOptions& o, const Points& points, int k, const PredictedGrasp& g, float* logits) {
  const int64_t n = points.rows();
  int64_t kept = 0;
  std::vector<char> ok(n, 1);
  for (int64_t v = 0; v < n; ++v) {
    for (int j = 0; j < k && ok[v]; ++j) {
      if (g.probability[j] < o.reach_from_probability) continue;  // not a contact: the hand need not be there
      ok[v] = o.reach->Admits(j, k, (points.row(v) - points.row(g.vertex[j])).norm(), o.reach_slack);
    }
    kept += ok[v];
  }
  if (kept == 0) return false;
  for (int64_t v = 0; v < n; ++v) {
    if (!ok[v]) logits[v] = -std::numeric_limits<float>::infinity();
  }
  return true;
}

// A vertex drawn from the `top` highest of `logits` (n values), in proportion to sigmoid(logit);
// masked (-inf) vertices are never drawn.
int64_t SampleTop(const float* logits, int64_t n, int top, Rng& rng) {
  std::vector<int64_t> order(n);
  for (int64_t v = 0; v < n; ++v) order[v] = v;
  const int64_t m = top <= 0 ? n : std::min<int64_t>(top, n);
  std::partial_sort(order.begin(), order.begin() + m, order.end(),
                    [&](int64_t a, int64_t b) { return logits[a] > logits[b]; });
  std::vector<double> weight(m);
  double total = 0;
  for (int64_t j = 0; j < m; ++j) {
    weight[j] = std::isinf(logits[order[j]]) ? 0.0 : 1.0 / (1.0 + std::exp(-static_cast<double>(logits[order[j]])));
    total += weight[j];
  }
  if (!(total > 0)) return order[0];
  double u = rng.Uniform() * total;
  for (int64_t j = 0; j < m; ++j) {
    u -= weight[j];
    if (u < 0 && weight[j] > 0) return order[j];
  }
  return order[0];
}

// Unit vectors from the cloud's centroid to each point (a point at the centroid gets zero).
Points Directions(const Points& points) {
  Points u = points.rowwise() - points.colwise().mean();
  for (Eigen::Index v = 0; v < u.rows(); ++v) {
    const double length = u.row(v).norm();
    if (length > 0) u.row(v) /= length;
  }
  return u;
}

// Lowers each vertex's logit by `spread` times the one-sidedness the chain's first k contacts
// would have with it as contact k (masked vertices stay masked).
void PenaliseOneSided(const Points& u, const PredictedGrasp& g, int k, double spread, float* logits) {
  Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
  for (int j = 0; j < k; ++j) sum += u.row(g.vertex[j]);
  for (Eigen::Index v = 0; v < u.rows(); ++v) {
    logits[v] -= static_cast<float>(spread * (sum + u.row(v)).norm() / (k + 1));
  }
}

}  // namespace

Prediction PredictContacts(GeoMatchNet& net, const NetHand& hand, const NetObject& object, const std::vector<int>& ranks,
                           const PredictOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  net->eval();
  const int64_t n = object.x.size(0);
  for (int r : ranks) {
    if (r < 0 || r >= n) throw Error("--topk rank " + std::to_string(r) + " is outside 0.." + std::to_string(n - 1));
  }
  if (options.candidates < 1) throw Error("--candidates must be at least 1");
  if (!(options.spread >= 0)) throw Error("--spread must be at least 0");
  const int c_count = options.candidates;
  GraphBatch batch;
  batch.object_x = object.x.unsqueeze(0);
  batch.hand_x = hand.x.unsqueeze(0);
  batch.object_adj = SparseFromCsr(object.row_ptr, object.cols, object.values, n);
  batch.hand_adj = SparseFromCsr(hand.row_ptr, hand.cols, hand.values, hand.x.size(0));
  batch.keypoints = torch::from_blob(const_cast<int64_t*>(hand.keypoint_vertex.data()), {1, kNumKeypoints}, torch::kLong).clone();
  batch = batch.To(net->parameters().front().device());
  const auto e = net->Encode(batch);
  Prediction p;
  const torch::Tensor prob = torch::sigmoid(e.likelihood[0]).cpu().contiguous();  // [N, 6]
  p.likelihood = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, kNumKeypoints, Eigen::RowMajor>>(
      prob.data_ptr<float>(), n, kNumKeypoints);
  const torch::Tensor order = std::get<1>(e.likelihood[0].select(1, 0).sort(0, /*descending=*/true)).cpu();
  // Every rank's chains walk the five AR steps together: one batch of G contact sets against
  // the object encoded once.
  const int64_t g_count = static_cast<int64_t>(ranks.size()) * c_count;
  const torch::Tensor x = batch.object_x[0];
  std::vector<int64_t> first(g_count);
  p.grasps.resize(g_count);
  for (int64_t i = 0; i < g_count; ++i) {
    first[i] = order[ranks[i / c_count]].item<int64_t>();
    p.grasps[i].rank = ranks[i / c_count];
    p.grasps[i].candidate = static_cast<int>(i % c_count);
    p.grasps[i].vertex[0] = static_cast<int>(first[i]);
    p.grasps[i].probability[0] = p.likelihood(p.grasps[i].vertex[0], 0);
  }
  torch::Tensor chosen = torch::tensor(first, torch::kLong).to(x.device()).unsqueeze(1);  // [G, k]
  Rng rng(options.seed);
  const Points directions = options.spread > 0 ? Directions(object.points) : Points();
  for (int k = 1; k < kNumKeypoints && g_count > 0; ++k) {
    const torch::Tensor previous = x.index_select(0, chosen.reshape({-1})).reshape({g_count, k, 3});
    const torch::Tensor logits = net->ArLogits(e, batch.object_x, k, previous).cpu().contiguous();  // [G, N]
    const torch::Tensor marginal = torch::sigmoid(logits);
    torch::Tensor masked = options.reach || options.spread > 0 ? logits.clone() : logits;
    for (int64_t i = 0; i < g_count && options.reach; ++i) {
      PredictedGrasp& g = p.grasps[i];
      if (!MaskUnreachable(options, object.points, k, g, masked[i].data_ptr<float>())) {
        ++g.reach_fallbacks;
      }
    }
    for (int64_t i = 0; i < g_count && options.spread > 0; ++i) {
      PenaliseOneSided(directions, p.grasps[i], k, options.spread, masked[i].data_ptr<float>());
    }
    torch::Tensor best = masked.argmax(1);
    for (int64_t i = 0; i < g_count; ++i) {
      if (p.grasps[i].candidate > 0 || options.sample_first) best[i].fill_(SampleTop(masked[i].data_ptr<float>(), n, options.sample_top, rng));
    }
    for (int64_t i = 0; i < g_count; ++i) {
      PredictedGrasp& g = p.grasps[i];
      g.marginals.push_back(Eigen::Map<const Eigen::VectorXf>(marginal[i].data_ptr<float>(), n));
      g.vertex[k] = static_cast<int>(best[i].item<int64_t>());
      g.probability[k] = g.marginals.back()[g.vertex[k]];
    }
    chosen = torch::cat({chosen, best.unsqueeze(1).to(x.device())}, 1);
  }
  for (PredictedGrasp& g : p.grasps) {
    for (int i = 0; i < kNumKeypoints; ++i) {
      g.flag[i] = g.probability[i] >= kContactProbability;
      g.contacts.row(i) = object.points.row(g.vertex[i]);
      g.normals.row(i) = object.normals.row(g.vertex[i]);
    }
  }
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

std::vector<std::vector<ContactChain>> PoseStepChains(const Prediction& p, int candidates, double unflagged_weight) {
  if (candidates < 1 || p.grasps.size() % static_cast<size_t>(candidates) != 0) {
    throw Error("a prediction of " + std::to_string(p.grasps.size()) + " chains is not made of " + std::to_string(candidates) +
                " per rank");
  }
  std::vector<std::vector<ContactChain>> grasps;
  for (size_t first = 0; first < p.grasps.size(); first += static_cast<size_t>(candidates)) {
    std::vector<ContactChain>& chains = grasps.emplace_back();
    for (size_t c = first; c < first + static_cast<size_t>(candidates); ++c) {
      const PredictedGrasp& g = p.grasps[c];
      ContactChain chain{g.contacts, g.normals};
      for (int i = 0; i < kNumKeypoints; ++i) chain.weights[i] = g.flag[i] ? 1.0 : unflagged_weight;
      chains.push_back(std::move(chain));
    }
  }
  return grasps;
}

}  // namespace geomatch
