#pragma once
// The GeoMatch network in LibTorch (docs/PROTOCOL.md, "Network"). Include only from core/model and
// its programs: this header pulls in torch (about 20 s per translation unit).
//   encoders   two GCNs (object, hand): graph conv 3 -> H, 3 x (H -> H), ReLU after each, then
//              Linear H -> E; the graph convolution multiplies by the sparse, row-normalised
//              adjacency D^-1 (A + I) (never a dense N x N matrix); embeddings L2-normalised
//   likelihood P_F(v, i) = <object embedding v, hand embedding at keypoint i> (a logit)
//   AR modules M_k, k = 1..5: MLP over [object proj (P), hand proj of keypoint k (P),
//              p_v - c_j for the k previous contacts j] -> 3 x ar_hidden -> 1 logit per vertex
//   loss       alpha BCE(P_F, C_O; pos_weight 500) + beta mean_k BCE(M_k, C_O(., k); pos_weight 200)
#include <torch/torch.h>

#include <vector>

#include "core/model/model_config.h"

namespace geomatch {

// One batch; B samples of N object and M hand points (graphs block-diagonal over the batch).
struct GraphBatch {
  torch::Tensor object_x;    // [B, N, 3] float
  torch::Tensor object_adj;  // sparse [B N, B N]
  torch::Tensor hand_x;      // [B, M, 3]
  torch::Tensor hand_adj;    // sparse [B M, B M]
  torch::Tensor keypoints;   // [B, 6] long: hand vertex of each keypoint
  torch::Tensor labels;      // [B, N, 6] float 0/1: contact map C_O
  torch::Tensor contacts;    // [B, 6] long: ground-truth contact vertex of each keypoint
  int64_t size() const { return object_x.size(0); }
  // The batch on `device` (the CPU, or CUDA with a CUDA build of LibTorch).
  GraphBatch To(const torch::Device& device) const;
};

// CUDA when this LibTorch build has it and a GPU is there, else the CPU.
torch::Device TrainingDevice();

class GcnEncoderImpl : public torch::nn::Module {
 public:
  GcnEncoderImpl(int hidden, int embedding);
  // x [B, N, 3], adj sparse [B N, B N] -> L2-normalised embeddings [B, N, E].
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& adj);

 private:
  std::vector<torch::nn::Linear> convs_;
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(GcnEncoder);

class GeoMatchNetImpl : public torch::nn::Module {
 public:
  explicit GeoMatchNetImpl(const ModelConfig& config);
  struct Encoded {
    torch::Tensor object, hand;            // [B, N, E], [B, M, E]
    torch::Tensor object_proj, hand_proj;  // [B, N, P], [B, 6, P] (keypoints only)
    torch::Tensor likelihood;              // [B, N, 6] logits P_F
  };
  Encoded Encode(const GraphBatch& batch);
  // Logits [B, N] of module M_k (k = 1..5) given the previous contact positions [B, k, 3].
  torch::Tensor ArLogits(const Encoded& e, const torch::Tensor& object_x, int k, const torch::Tensor& previous);
  struct Output {
    torch::Tensor likelihood;              // [B, N, 6]
    std::vector<torch::Tensor> ar;         // 5 x [B, N] (M_1 .. M_5)
  };
  // Training pass with teacher forcing: the previous contacts are the ground-truth ones.
  Output Forward(const GraphBatch& batch);
  const ModelConfig& config() const { return config_; }

 private:
  ModelConfig config_;
  GcnEncoder object_encoder_{nullptr}, hand_encoder_{nullptr};
  torch::nn::Linear object_proj_{nullptr}, hand_proj_{nullptr};
  std::vector<torch::nn::Sequential> ar_;
  torch::Tensor log_logit_scale_;  // log s of the P_F logits s * cosine
};
TORCH_MODULE(GeoMatchNet);

struct LossTerms {
  torch::Tensor total, contact, ar;  // scalars
};
LossTerms GeoMatchLoss(const GeoMatchNetImpl::Output& out, const GraphBatch& batch, const ModelConfig& config);

// Sparse [n, n] float tensor from CSR parts (row pointers, column indices, values).
torch::Tensor SparseFromCsr(const std::vector<int64_t>& row_ptr, const std::vector<int64_t>& cols,
                            const std::vector<float>& values, int64_t n);

}  // namespace geomatch
