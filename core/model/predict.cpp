#include "core/model/predict.h"

#include <chrono>

#include "core/common/error.h"

namespace geomatch {

Prediction PredictContacts(GeoMatchNet& net, const NetHand& hand, const NetObject& object, const std::vector<int>& ranks) {
  const auto t0 = std::chrono::steady_clock::now();
  torch::NoGradGuard no_grad;
  net->eval();
  const int64_t n = object.x.size(0);
  for (int r : ranks) {
    if (r < 0 || r >= n) throw Error("--topk rank " + std::to_string(r) + " is outside 0.." + std::to_string(n - 1));
  }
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
  for (int rank : ranks) {
    PredictedGrasp g;
    g.rank = rank;
    g.vertex[0] = static_cast<int>(order[rank].item<int64_t>());
    g.probability[0] = p.likelihood(g.vertex[0], 0);
    const torch::Tensor x = batch.object_x[0];
    torch::Tensor previous = x[g.vertex[0]].reshape({1, 1, 3});
    for (int k = 1; k < kNumKeypoints; ++k) {
      const torch::Tensor logits = net->ArLogits(e, batch.object_x, k, previous)[0];
      const torch::Tensor marginal = torch::sigmoid(logits).cpu().contiguous();
      g.marginals.push_back(Eigen::Map<const Eigen::VectorXf>(marginal.data_ptr<float>(), n));
      g.vertex[k] = static_cast<int>(logits.argmax().item<int64_t>());
      g.probability[k] = g.marginals.back()[g.vertex[k]];
      previous = torch::cat({previous, x[g.vertex[k]].reshape({1, 1, 3})}, 1);
    }
    for (int i = 0; i < kNumKeypoints; ++i) {
      g.flag[i] = g.probability[i] >= 0.5;
      g.contacts.row(i) = object.points.row(g.vertex[i]);
      g.normals.row(i) = object.normals.row(g.vertex[i]);
    }
    p.grasps.push_back(std::move(g));
  }
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

}  // namespace geomatch
