#include "core/model/geomatch_net.h"

#include <cmath>

#include "core/common/error.h"
#include "core/hand/keypoints.h"

namespace geomatch {

namespace F = torch::nn::functional;

GcnEncoderImpl::GcnEncoderImpl(int hidden, int embedding) {
  const int inputs[4] = {3, hidden, hidden, hidden};
  for (int l = 0; l < 4; ++l) {
    convs_.push_back(register_module("conv" + std::to_string(l), torch::nn::Linear(inputs[l], hidden)));
  }
  out_ = register_module("out", torch::nn::Linear(hidden, embedding));
}

torch::Tensor GcnEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& adj) {
  const int64_t b = x.size(0), n = x.size(1);
  torch::Tensor h = x.reshape({b * n, x.size(2)});
  for (size_t l = 0; l < convs_.size(); ++l) {
    // A (H W) + b = (A H) W + b; the narrow side goes through the sparse product first.
    h = l == 0 ? convs_[l]->forward(torch::mm(adj, h)) : torch::mm(adj, convs_[l]->forward(h));
    h = torch::relu(h);
  }
  h = out_->forward(h);
  return F::normalize(h, F::NormalizeFuncOptions().dim(1)).reshape({b, n, -1});
}

GeoMatchNetImpl::GeoMatchNetImpl(const ModelConfig& config) : config_(config) {
  object_encoder_ = register_module("object_encoder", GcnEncoder(config.hidden, config.embedding));
  hand_encoder_ = register_module("hand_encoder", GcnEncoder(config.hidden, config.embedding));
  object_proj_ = register_module(
      "object_proj", torch::nn::Linear(torch::nn::LinearOptions(config.embedding, config.projection).bias(false)));
  hand_proj_ = register_module(
      "hand_proj", torch::nn::Linear(torch::nn::LinearOptions(config.embedding, config.projection).bias(false)));
  if (!(config.logit_scale > 0) || !(config.input_scale > 0)) {
    throw Error("model config: logit_scale and input_scale must be positive");
  }
  log_logit_scale_ = register_parameter("log_logit_scale", torch::full({1}, std::log(config.logit_scale)));
  for (int k = 1; k < kNumKeypoints; ++k) {
    const int in = 2 * config.projection + 3 * k;
    torch::nn::Sequential mlp(torch::nn::Linear(in, config.ar_hidden), torch::nn::ReLU(),
                              torch::nn::Linear(config.ar_hidden, config.ar_hidden), torch::nn::ReLU(),
                              torch::nn::Linear(config.ar_hidden, config.ar_hidden), torch::nn::ReLU(),
                              torch::nn::Linear(config.ar_hidden, 1));
    ar_.push_back(register_module("ar" + std::to_string(k), mlp));
  }
}

GeoMatchNetImpl::Encoded GeoMatchNetImpl::Encode(const GraphBatch& batch) {
  Encoded e;
  const double s = config_.input_scale;
  e.object = object_encoder_->forward(batch.object_x * s, batch.object_adj);
  e.hand = hand_encoder_->forward(batch.hand_x * s, batch.hand_adj);
  // The paper's keypoint k: the hand embedding at keypoint k's graph vertex.
  const torch::Tensor index = batch.keypoints.unsqueeze(2).expand({-1, -1, e.hand.size(2)});
  const torch::Tensor at_keypoints = torch::gather(e.hand, 1, index);  // [B, 6, E]
  e.likelihood = torch::bmm(e.object, at_keypoints.transpose(1, 2)) * log_logit_scale_.exp();  // [B, N, 6]
  e.object_proj = object_proj_->forward(e.object);
  e.hand_proj = hand_proj_->forward(at_keypoints);
  return e;
}

torch::Tensor GeoMatchNetImpl::ArLogits(const Encoded& e, const torch::Tensor& object_x, int k,
                                        const torch::Tensor& previous) {
  if (k < 1 || k >= kNumKeypoints) throw Error("AR module index must be 1..5");
  const int64_t b = object_x.size(0), n = object_x.size(1);
  std::vector<torch::Tensor> parts = {e.object_proj, e.hand_proj.select(1, k).unsqueeze(1).expand({b, n, -1})};
  for (int j = 0; j < k; ++j) parts.push_back((object_x - previous.select(1, j).unsqueeze(1)) * config_.input_scale);
  const torch::Tensor input = torch::cat(parts, 2).reshape({b * n, -1});
  return ar_[k - 1]->forward(input).reshape({b, n});
}

GeoMatchNetImpl::Output GeoMatchNetImpl::Forward(const GraphBatch& batch) {
  const Encoded e = Encode(batch);
  Output out;
  out.likelihood = e.likelihood;
  // Teacher forcing: the ground-truth contact positions of keypoints 0..4.
  const torch::Tensor index = batch.contacts.unsqueeze(2).expand({-1, -1, 3});
  const torch::Tensor truth = torch::gather(batch.object_x, 1, index);  // [B, 6, 3]
  for (int k = 1; k < kNumKeypoints; ++k) out.ar.push_back(ArLogits(e, batch.object_x, k, truth.narrow(1, 0, k)));
  return out;
}

LossTerms GeoMatchLoss(const GeoMatchNetImpl::Output& out, const GraphBatch& batch, const ModelConfig& c) {
  LossTerms loss;
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32);
  loss.contact = F::binary_cross_entropy_with_logits(
      out.likelihood, batch.labels,
      F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(torch::full({1}, c.pos_weight_contact, opts)));
  torch::Tensor ar = torch::zeros({}, opts);
  for (int k = 1; k < kNumKeypoints; ++k) {
    ar = ar + F::binary_cross_entropy_with_logits(
                  out.ar[k - 1], batch.labels.select(2, k),
                  F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(torch::full({1}, c.pos_weight_ar, opts)));
  }
  loss.ar = ar / (kNumKeypoints - 1);
  loss.total = c.alpha * loss.contact + c.beta * loss.ar;
  return loss;
}

GraphBatch GraphBatch::To(const torch::Device& device) const {
  if (object_x.device() == device) return *this;
  auto move = [&](const torch::Tensor& t) { return t.defined() ? t.to(device) : t; };
  return {move(object_x), move(object_adj), move(hand_x), move(hand_adj), move(keypoints), move(labels), move(contacts)};
}

torch::Device TrainingDevice() { return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU); }

torch::Tensor SparseFromCsr(const std::vector<int64_t>& row_ptr, const std::vector<int64_t>& cols,
                            const std::vector<float>& values, int64_t n) {
  std::vector<int64_t> rows(cols.size());
  for (int64_t r = 0; r < n; ++r) {
    for (int64_t k = row_ptr[r]; k < row_ptr[r + 1]; ++k) rows[k] = r;
  }
  const auto nnz = static_cast<int64_t>(cols.size());
  torch::Tensor index = torch::empty({2, nnz}, torch::kLong);
  std::copy(rows.begin(), rows.end(), index[0].data_ptr<int64_t>());
  std::copy(cols.begin(), cols.end(), index[1].data_ptr<int64_t>());
  torch::Tensor v = torch::from_blob(const_cast<float*>(values.data()), {nnz}, torch::kFloat32).clone();
  return torch::sparse_coo_tensor(index, v, {n, n}).coalesce();
}

}  // namespace geomatch
