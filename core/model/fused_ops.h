#pragma once
// Hand-written kernels for the network's memory-bound steps, with their own backward passes
// (docs/PROTOCOL.md, "Network"; measured in docs/PERFORMANCE.md, "Training speed"). Include only from
// core/model: this header pulls in torch.
//   GraphAdjacency  the sparse adjacency of a batch as CSR rows and, for the backward pass, CSR
//                   columns, built once per encoder call from LibTorch's coalesced COO tensor
//   GraphProduct    A h: LibTorch's COO product transposes and coalesces A again in every backward
//                   pass (about 8 ms for 16384 rows); this one keeps A^T from the start
//   RowNormalize    h / max(|h|, 1e-12) row by row, as torch::nn::functional::normalize, in one
//                   pass each way instead of five
//   BatchedRowDotsAndProjection  the P_F logits (each object vertex's embedding against the K
//                   keypoints' ones) and the object's projection for the AR modules
//   LinearGraphRelu  a graph convolution layer max(A (h W^T + b), 0), the bias gradient summed in
//                   the graph product's backward pass
//   ClipAndAdamStep  the optimiser step: value clipping and Adam in one pass over all parameters
//   LinearRelu, LinearReluDot, AddRelu  a ReLU after a linear layer or a broadcast sum: the backward
//                   pass masks the gradient and sums it for the bias in one pass instead of three
// All fall back to LibTorch's own operators for tensors that are not float32 on the CPU.
#include <torch/torch.h>

namespace geomatch {

struct GraphAdjacency {
  // From a coalesced sparse COO [n, n] float tensor.
  explicit GraphAdjacency(const torch::Tensor& coo);
  torch::Tensor coo;                        // the tensor it came from (the fallback uses it)
  torch::Tensor row_ptr, cols, values;      // A as CSR: int64 [n + 1], int64 [nnz], float [nnz]
  torch::Tensor t_row_ptr, t_cols, t_values;  // A^T as CSR
  int64_t n = 0;
};

// A h for h [n, C] (any C), or max(A h, 0) with relu; differentiable in h.
torch::Tensor GraphProduct(const GraphAdjacency& a, const torch::Tensor& h, bool relu = false);

// max(A (h W^T + b), 0) for h [n, K], W [O, K], b [O]: a graph convolution layer; differentiable in
// h, W and b, with b's gradient summed in the graph product's backward pass.
torch::Tensor LinearGraphRelu(const GraphAdjacency& a, const torch::Tensor& h, const torch::Tensor& w,
                              const torch::Tensor& b);

// max(x W^T + b, 0) for x [R, K], W [O, K], b [O]: torch::relu(linear) in fewer passes.
torch::Tensor LinearRelu(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b);

// max(x W^T + b, 0) . u + d for u [O], d [1]: LinearRelu followed by a layer with one output, [R].
torch::Tensor LinearReluDot(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, const torch::Tensor& u,
                            const torch::Tensor& d);

// {a k^T, a W^T} for a [B, N, E], k [B, K, E] and W [P, E]: each row's dots with its sample's K rows
// of k (the P_F logits: torch::bmm with a transposed k, whose backward BLAS runs at a few GFLOP/s at
// K = 6) and a bias-free projection of the same rows (the AR modules' input), whose backward pass
// adds the projection's share of a's gradient in the product itself.
std::pair<torch::Tensor, torch::Tensor> BatchedRowDotsAndProjection(const torch::Tensor& a, const torch::Tensor& k,
                                                                    const torch::Tensor& w);

// max(a + c, 0) for a [B, N, R] (or [1, N, R], broadcast) and c [B, R] broadcast over N.
torch::Tensor AddRelu(const torch::Tensor& a, const torch::Tensor& c);

// Each row of h [R, C] divided by its Euclidean norm (at least 1e-12); differentiable.
torch::Tensor RowNormalize(const torch::Tensor& h);

// One optimiser step of training: every gradient clamped to [-clip, clip], then Adam's update with
// torch::optim::Adam's formula, options and state (so checkpoints keep its format). On the CPU it
// is one parallel pass over all parameters: LibTorch's clamp and Adam took about ten operators,
// each a parallel region, per parameter (22-26 ms a step at the paper preset with 2 threads, 5 ms
// with 1). The gradients are released afterwards, so the next backward pass writes them instead of
// adding them to zeros. Throws geomatch::Error for weight decay or AMSGrad, which it does not do.
void ClipAndAdamStep(torch::optim::Adam& optimizer, double clip);

}  // namespace geomatch
