#include "core/model/geomatch_net.h"

#include <cmath>

#include "core/common/error.h"
#include "core/model/fused_ops.h"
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
  const GraphAdjacency a(adj);  // A and A^T as CSR, once for the four layers
  torch::Tensor h = x.reshape({b * n, x.size(2)});
  for (size_t l = 0; l < convs_.size(); ++l) {
    // A (H W) + b = (A H) W + b; the narrow side goes through the sparse product first.
    h = l == 0 ? LinearRelu(GraphProduct(a, h), convs_[l]->weight, convs_[l]->bias)
               : LinearGraphRelu(a, h, convs_[l]->weight, convs_[l]->bias);
  }
  return RowNormalize(out_->forward(h)).reshape({b, n, -1});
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
  auto [dots, object_proj] = BatchedRowDotsAndProjection(e.object, at_keypoints, object_proj_->weight);
  e.likelihood = dots * log_logit_scale_.exp();  // [B, N, 6]
  e.object_proj = std::move(object_proj);        // [B, N, P], object_proj_ has no bias
  e.hand_proj = hand_proj_->forward(at_keypoints);
  return e;
}

torch::Tensor GeoMatchNetImpl::ArLogits(const Encoded& e, const torch::Tensor& object_x, int k,
                                        const torch::Tensor& previous) {
  if (k < 1 || k >= kNumKeypoints) throw Error("AR module index must be 1..5");
  const int64_t b = previous.size(0), n = object_x.size(1), p = config_.projection;
  if (object_x.size(0) != b && object_x.size(0) != 1) throw Error("AR module: object batch does not match the contacts");
  // The first layer applied to [object proj, hand proj of keypoint k, s (x - c_0) .. s (x - c_{k-1})]
  // without building that input: with W = [W_o | W_h | W_0 .. W_{k-1}],
  //   W . input + bias = W_o proj(v) + s (sum_j W_j) x_v  +  (W_h hand_k + bias - s sum_j W_j c_j),
  // a per-vertex part and a per-sample constant. Same numbers as the concatenation (up to
  // rounding), no [B N, 2P + 3k] copy, and a 2048-point object encoded once serves every
  // grasp of a batch of contacts at inference (object tensors of batch 1 broadcast).
  // Layers of ar_[k - 1]: 0 Linear(2P + 3k, R), 2 and 4 Linear(R, R), 6 Linear(R, 1); ReLUs between.
  const torch::nn::Sequential& seq = ar_[k - 1];
  auto linear = [&](size_t i) { return seq->ptr(i)->as<torch::nn::LinearImpl>(); };
  const torch::Tensor& w = linear(0)->weight;  // [R, 2P + 3k]
  const double s = config_.input_scale;
  const torch::Tensor w_rel = w.narrow(1, 2 * p, 3 * k).reshape({-1, k, 3});  // [R, k, 3]
  // The per-vertex part as one product over [proj(v) | s x_v] (K = P + 3), not a K = P and a K = 3
  // product and their sum: two fewer passes over a [B N, R] tensor each way.
  const torch::Tensor vertex_in = torch::cat({e.object_proj, object_x * s}, 2);                // [B|1, N, P + 3]
  const torch::Tensor w_vertex = torch::cat({w.narrow(1, 0, p), w_rel.sum(1)}, 1);             // [R, P + 3]
  const torch::Tensor per_vertex = torch::matmul(vertex_in, w_vertex.t());                      // [B|1, N, R]
  const torch::Tensor shift = torch::einsum("bjc,rjc->br", {previous * s, w_rel});  // [B, R]
  const torch::Tensor per_sample =
      torch::matmul(e.hand_proj.select(1, k), w.narrow(1, p, p).t()) + linear(0)->bias - shift;  // [B, R]
  torch::Tensor h = AddRelu(per_vertex, per_sample).reshape({b * n, -1});
  h = LinearRelu(h, linear(2)->weight, linear(2)->bias);
  // The last layer R -> 1 as a matrix-vector product, fused with the layer before: autograd would
  // form the input gradient as a [B N, R] outer product and then mask it; as a [B N, 1] x [1, R]
  // matrix product it took 35 ms a call.
  const torch::nn::LinearImpl* last = linear(6);
  return LinearReluDot(h, linear(4)->weight, linear(4)->bias, last->weight.squeeze(0), last->bias).reshape({b, n});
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
  // CSR whose columns rise within each row is already in COO's coalesced order (the k-NN graphs
  // and their block diagonals are): no sort, which took about 8 ms for a batch of 16384 rows.
  bool sorted = true;
  for (int64_t r = 0; r < n && sorted; ++r) {
    for (int64_t k = row_ptr[r] + 1; k < row_ptr[r + 1]; ++k) sorted = sorted && cols[k - 1] < cols[k];
  }
  if (!sorted) return torch::sparse_coo_tensor(index, v, {n, n}).coalesce();
  return torch::sparse_coo_tensor(index, v, {n, n})._coalesced_(true);
}

}  // namespace geomatch
