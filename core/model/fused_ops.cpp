#include "core/model/fused_ops.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/hand/keypoints.h"
#include "core/model/row_kernels.h"

namespace geomatch {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
using namespace row_kernels;  // NOLINT: the kernels these functions are made of

constexpr double kNormEps = 1e-12;  // torch::nn::functional::normalize's default
constexpr int64_t kRowGrain = 128;  // rows per task of at::parallel_for
// Rows per partial column sum (bias and keypoint gradients): the same sums for any thread count.
constexpr int64_t kSumBlock = 512;

bool OnCpuAsFloat(const torch::Tensor& t) { return t.device().is_cpu() && t.scalar_type() == torch::kFloat; }
// A tensor the row kernels can walk as one float array.
bool Plain(const torch::Tensor& t) { return OnCpuAsFloat(t) && t.is_contiguous(); }

// out = M h for M given as CSR (row pointers, columns, values), h [cols, C] contiguous float; with
// `mask` defined, h's entries count only where mask's are positive; with `relu`, out is clamped at 0.
// With `block_sums`, also out's column sums over each block of kSumBlock rows [rows / block, C],
// each summed right after its block is written (still in cache).
torch::Tensor CsrTimesDense(const torch::Tensor& row_ptr, const torch::Tensor& cols, const torch::Tensor& values,
                            const torch::Tensor& h, const torch::Tensor& mask = {}, bool relu = false,
                            torch::Tensor* block_sums = nullptr) {
  const int64_t rows = row_ptr.size(0) - 1, c = h.size(1);
  torch::Tensor out = torch::empty({rows, c}, h.options());
  const int64_t* rp = row_ptr.data_ptr<int64_t>();
  const int64_t* col = cols.data_ptr<int64_t>();
  const float* v = values.data_ptr<float>();
  const float* x = h.data_ptr<float>();
  float* o = out.data_ptr<float>();
  const float* m = mask.defined() ? mask.data_ptr<float>() : nullptr;
  const int64_t blocks = (rows + kSumBlock - 1) / kSumBlock;
  if (block_sums) *block_sums = torch::zeros({blocks, c}, h.options());
  float* sums = block_sums ? block_sums->data_ptr<float>() : nullptr;
  at::parallel_for(0, blocks, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      const int64_t begin = b * kSumBlock, end = std::min(rows, begin + kSumBlock);
      CsrRows(rp, col, v, x, m, relu, c, begin, end, o);
      if (sums) AddColumnSums(o + begin * c, end - begin, c, sums + b * c);
    }
  });
  return out;
}

// The gradient masked where y > 0, and its column sums over each block of `block` consecutive rows
// [rows / block, C]. The gradient is `grad` (y's shape), or with `scale` [rows] defined the outer
// product of scale and the vector grad [C].
// With `scaled_y_sums`, also the block sums of scale[r] y[r] (scale must be defined).
std::pair<torch::Tensor, torch::Tensor> MaskAndBlockSums(const torch::Tensor& grad, const torch::Tensor& y,
                                                         int64_t block, const torch::Tensor& scale = {},
                                                         torch::Tensor* scaled_y_sums = nullptr) {
  const torch::Tensor g = grad.contiguous(), sc = scale.defined() ? scale.contiguous() : scale;
  const int64_t c = y.size(-1), rows = y.numel() / c, blocks = (rows + block - 1) / block;
  torch::Tensor out = torch::empty_like(y), sums = torch::zeros({blocks, c}, y.options());
  if (scaled_y_sums) *scaled_y_sums = torch::zeros({blocks, c}, y.options());
  const float* gp = g.data_ptr<float>();
  const float* scp = sc.defined() ? sc.data_ptr<float>() : nullptr;
  const float* yp = y.data_ptr<float>();
  float* op = out.data_ptr<float>();
  float* sp = sums.data_ptr<float>();
  float* ysp = scaled_y_sums ? scaled_y_sums->data_ptr<float>() : nullptr;
  at::parallel_for(0, blocks, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      MaskRowsAndSum(gp, scp, yp, c, b * block, std::min(rows, (b + 1) * block), op, sp + b * c,
                     ysp ? ysp + b * c : nullptr);
    }
  });
  return {out, sums};
}

class GraphProductFunction : public torch::autograd::Function<GraphProductFunction> {
 public:
  // Inputs after h: A's and A^T's CSR parts (not differentiated). With relu, y = max(A h, 0) and
  // the backward pass is A^T (g where y > 0).
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& h, const torch::Tensor& row_ptr,
                               const torch::Tensor& cols, const torch::Tensor& values, const torch::Tensor& t_row_ptr,
                               const torch::Tensor& t_cols, const torch::Tensor& t_values, bool relu) {
    torch::Tensor y = CsrTimesDense(row_ptr, cols, values, h.contiguous(), {}, relu);
    ctx->save_for_backward({t_row_ptr, t_cols, t_values, relu ? y : torch::Tensor()});
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list t = ctx->get_saved_variables();
    return {CsrTimesDense(t[0], t[1], t[2], grad[0].contiguous(), t[3]), {}, {}, {}, {}, {}, {}, {}};
  }
};

// max(x W^T + b, 0), the ReLU in place on the product's output.
torch::Tensor AddmmRelu(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  torch::Tensor y = torch::addmm(b, x, w.t());
  y.clamp_min_(0);
  return y;
}

// A linear layer's gradients {x (if asked), W, b} from g, the gradient before its ReLU, and g's
// block column sums.
variable_list LinearGrads(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& g,
                          const torch::Tensor& sums) {
  torch::Tensor dx = ctx->needs_input_grad(0) ? torch::mm(g, w) : torch::Tensor();
  return {dx, torch::mm(g.t(), x), sums.sum(0)};
}

// y = max(A (h W^T + b), 0), a graph convolution layer. Backward, A^T (g where y > 0) and its column
// sums for b come from one pass: autograd's linear layer summed that [rows, C] gradient again.
class LinearGraphReluFunction : public torch::autograd::Function<LinearGraphReluFunction> {
 public:
  // Inputs after b: A's and A^T's CSR parts (not differentiated).
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& h, const torch::Tensor& w,
                               const torch::Tensor& b, const torch::Tensor& row_ptr, const torch::Tensor& cols,
                               const torch::Tensor& values, const torch::Tensor& t_row_ptr, const torch::Tensor& t_cols,
                               const torch::Tensor& t_values) {
    const torch::Tensor t = torch::addmm(b, h, w.t());
    torch::Tensor y = CsrTimesDense(row_ptr, cols, values, t, {}, /*relu=*/true);
    ctx->save_for_backward({h, w, t_row_ptr, t_cols, t_values, y});
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list s = ctx->get_saved_variables();
    torch::Tensor sums;
    const torch::Tensor g = CsrTimesDense(s[2], s[3], s[4], grad[0].contiguous(), s[5], false, &sums);
    variable_list grads = LinearGrads(ctx, s[0], s[1], g, sums);
    grads.resize(9);  // none for the CSR parts
    return grads;
  }
};

// y = max(x W^T + b, 0) with one pass in the backward pass for the ReLU's mask and b's gradient.
class LinearReluFunction : public torch::autograd::Function<LinearReluFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& w,
                               const torch::Tensor& b) {
    torch::Tensor y = AddmmRelu(x, w, b);
    ctx->save_for_backward({x, w, y});
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list s = ctx->get_saved_variables();
    const auto [g, sums] = MaskAndBlockSums(grad[0], s[2], kSumBlock);
    return LinearGrads(ctx, s[0], s[1], g, sums);
  }
};

// y = max(x W^T + b, 0) . u + d for u [O] and d [1]: a linear layer with a ReLU and then the R -> 1
// output layer. Backward, the outer product g u^T, the ReLU's mask and b's gradient are one pass.
class LinearReluDotFunction : public torch::autograd::Function<LinearReluDotFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& w,
                               const torch::Tensor& b, const torch::Tensor& u, const torch::Tensor& d) {
    // The ReLU and the dot product with u in one pass over the product's output.
    torch::Tensor y = torch::addmm(b, x, w.t());
    const torch::Tensor uc = u.contiguous();
    const int64_t rows = y.size(0), c = y.size(1);
    torch::Tensor out = torch::empty({rows}, y.options());
    float* yp = y.data_ptr<float>();
    const float* up = uc.data_ptr<float>();
    const float dv = d.item<float>();
    float* op = out.data_ptr<float>();
    at::parallel_for(0, rows, kRowGrain, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end; ++r) op[r] = ReluDotRow(yp + r * c, up, c) + dv;
    });
    ctx->save_for_backward({x, w, y, uc});
    return out;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list s = ctx->get_saved_variables();
    const torch::Tensor g_out = grad[0].contiguous();
    torch::Tensor u_sums;  // u's gradient y^T g_out, in the same pass as the mask
    const auto [g, sums] = MaskAndBlockSums(s[3], s[2], kSumBlock, g_out, &u_sums);
    variable_list grads = LinearGrads(ctx, s[0], s[1], g, sums);
    grads.push_back(u_sums.sum(0));
    grads.push_back(g_out.sum().reshape({1}));
    return grads;
  }
};

// y[b, n, i] = a[b, n] . k[b, i] for a [B, N, E] and k [B, K, E], both contiguous.
torch::Tensor RowDotsForward(const torch::Tensor& a, const torch::Tensor& k) {
  const int64_t batch = a.size(0), n = a.size(1), e = a.size(2), nk = k.size(1);
  torch::Tensor y = torch::empty({batch, n, nk}, a.options());
  const float* ap = a.data_ptr<float>();
  const float* kp = k.data_ptr<float>();
  float* yp = y.data_ptr<float>();
  at::parallel_for(0, batch * n, kRowGrain, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) RowDots(ap + r * e, kp + (r / n) * nk * e, nk, e, yp + r * nk);
  });
  return y;
}

// Its gradients {da, dk} from g [B, N, K], in one pass over a.
std::pair<torch::Tensor, torch::Tensor> RowDotsGrads(const torch::Tensor& a, const torch::Tensor& k,
                                                     const torch::Tensor& g_in) {
  const torch::Tensor g = g_in.contiguous();
  const int64_t batch = a.size(0), n = a.size(1), e = a.size(2), nk = k.size(1);
  const int64_t blocks_per_sample = (n + kSumBlock - 1) / kSumBlock;
  torch::Tensor da = torch::empty_like(a), partial = torch::zeros({batch, blocks_per_sample, nk, e}, a.options());
  const float* ap = a.data_ptr<float>();
  const float* kp = k.data_ptr<float>();
  const float* gp = g.data_ptr<float>();
  float* dap = da.data_ptr<float>();
  float* pp = partial.data_ptr<float>();
  at::parallel_for(0, batch * blocks_per_sample, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t blk = b0; blk < b1; ++blk) {
      const int64_t sample = blk / blocks_per_sample, first = (blk % blocks_per_sample) * kSumBlock;
      for (int64_t r = sample * n + first; r < sample * n + std::min(n, first + kSumBlock); ++r) {
        RowDotsBackward(ap + r * e, kp + sample * nk * e, gp + r * nk, nk, e, dap + r * e, pp + blk * nk * e);
      }
    }
  });
  return {da, partial.sum(1)};
}

// {a k^T, a W^T}: the row dots and a bias-free projection of the same rows. Backward, the
// projection's share of a's gradient goes into the dots' share by the product itself (beta 1):
// no zeroing pass over a [B N, E] gradient and no separate sum of the two.
class RowDotsAndProjectionFunction : public torch::autograd::Function<RowDotsAndProjectionFunction> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& a_in, const torch::Tensor& k_in,
                               const torch::Tensor& w) {
    const torch::Tensor a = a_in.contiguous(), k = k_in.contiguous();
    ctx->save_for_backward({a, k, w});
    return {RowDotsForward(a, k), torch::matmul(a, w.t())};
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list s = ctx->get_saved_variables();
    const torch::Tensor &a = s[0], &k = s[1], &w = s[2];
    // Both gradients are defined: LibTorch passes zeros for an output that was not used.
    auto [da, dk] = RowDotsGrads(a, k, grad[0]);
    const torch::Tensor g = grad[1].reshape({-1, w.size(0)}), rows = a.view({-1, a.size(2)});
    da.view({-1, a.size(2)}).addmm_(g, w);
    return {da, dk, torch::mm(g.t(), rows)};
  }
};

// y = max(a + c, 0) for a [B|1, N, R] and c [B, R] broadcast over N, with one pass back.
class AddReluFunction : public torch::autograd::Function<AddReluFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& a, const torch::Tensor& c) {
    const torch::Tensor ac = a.contiguous(), cc = c.contiguous();
    const int64_t batch = cc.size(0), n = ac.size(1), width = ac.size(2);
    const bool shared = ac.size(0) == 1;  // one object for every sample (inference)
    torch::Tensor y = torch::empty({batch, n, width}, a.options());
    const float* ap = ac.data_ptr<float>();
    const float* cp = cc.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    at::parallel_for(0, batch * n, kRowGrain, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end; ++r) {
        AddReluRow(ap + (shared ? r % n : r) * width, cp + (r / n) * width, width, yp + r * width);
      }
    });
    ctx->save_for_backward({y});
    ctx->saved_data["a_batch"] = a.size(0);
    return y;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const torch::Tensor y = ctx->get_saved_variables()[0];
    const auto [g, sums] = MaskAndBlockSums(grad[0], y, y.size(1));  // one block per sample
    const bool broadcast = ctx->saved_data["a_batch"].toInt() == 1 && y.size(0) > 1;
    return {broadcast ? g.sum(0, true) : g, sums};
  }
};

class RowNormalizeFunction : public torch::autograd::Function<RowNormalizeFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& input) {
    const torch::Tensor h = input.contiguous();
    const int64_t rows = h.size(0), c = h.size(1);
    torch::Tensor y = torch::empty_like(h), denom = torch::empty({rows}, h.options());
    const float* x = h.data_ptr<float>();
    float* out = y.data_ptr<float>();
    float* d = denom.data_ptr<float>();
    at::parallel_for(0, rows, kRowGrain, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end; ++r) {
        const float* row = x + r * c;
        // Below eps the divisor is eps itself and no gradient passes through the norm: -d marks it.
        const double norm = std::sqrt(static_cast<double>(Dot(row, row, c)));
        const float inv = static_cast<float>(1.0 / std::max(norm, kNormEps));
        d[r] = norm >= kNormEps ? static_cast<float>(norm) : -static_cast<float>(kNormEps);
        ScaledResidual(row, row, 0.0f, inv, c, out + r * c);
      }
    });
    ctx->save_for_backward({y, denom});
    return y;
  }
  // With n = |x| >= eps: d(x / n) = (g - y (y . g)) / n; below eps, d(x / eps) = g / eps.
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const variable_list saved = ctx->get_saved_variables();
    const torch::Tensor g_in = grad[0].contiguous();
    const int64_t rows = g_in.size(0), c = g_in.size(1);
    torch::Tensor dx = torch::empty_like(g_in);
    const float* y = saved[0].data_ptr<float>();
    const float* d = saved[1].data_ptr<float>();
    const float* g = g_in.data_ptr<float>();
    float* out = dx.data_ptr<float>();
    at::parallel_for(0, rows, kRowGrain, [&](int64_t begin, int64_t end) {
      for (int64_t r = begin; r < end; ++r) {
        const float* yr = y + r * c;
        const float* gr = g + r * c;
        const float dot = d[r] > 0 ? Dot(yr, gr, c) : 0.0f;
        ScaledResidual(gr, yr, dot, 1.0f / std::abs(d[r]), c, out + r * c);
      }
    });
    return {dx};
  }
};

}  // namespace

GraphAdjacency::GraphAdjacency(const torch::Tensor& sparse) {
  if (!sparse.is_sparse() || sparse.dim() != 2 || sparse.size(0) != sparse.size(1)) {
    throw Error("graph adjacency: expected a square sparse COO tensor");
  }
  coo = sparse.is_coalesced() ? sparse : sparse.coalesce();
  n = coo.size(0);
  if (!OnCpuAsFloat(coo)) return;  // GraphProduct uses LibTorch's product
  const torch::Tensor index = coo._indices();  // [2, nnz], sorted by row, then column
  const torch::Tensor v = coo._values().contiguous();
  const int64_t nnz = v.size(0);
  const auto ri = index[0].contiguous(), ci = index[1].contiguous();
  const int64_t* r = ri.data_ptr<int64_t>();
  const int64_t* c = ci.data_ptr<int64_t>();
  const float* val = v.data_ptr<float>();
  row_ptr = torch::zeros({n + 1}, torch::kLong);
  t_row_ptr = torch::zeros({n + 1}, torch::kLong);
  int64_t* rp = row_ptr.data_ptr<int64_t>();
  int64_t* trp = t_row_ptr.data_ptr<int64_t>();
  for (int64_t k = 0; k < nnz; ++k) {
    ++rp[r[k] + 1];
    ++trp[c[k] + 1];
  }
  for (int64_t i = 0; i < n; ++i) {
    rp[i + 1] += rp[i];
    trp[i + 1] += trp[i];
  }
  cols = ci;
  values = v;
  // A^T by a counting sort on the column: entries stay in row order within each column.
  t_cols = torch::empty({nnz}, torch::kLong);
  t_values = torch::empty({nnz}, torch::kFloat);
  int64_t* tc = t_cols.data_ptr<int64_t>();
  float* tv = t_values.data_ptr<float>();
  std::vector<int64_t> next(trp, trp + n);
  for (int64_t k = 0; k < nnz; ++k) {
    const int64_t at = next[c[k]]++;
    tc[at] = r[k];
    tv[at] = val[k];
  }
}

torch::Tensor GraphProduct(const GraphAdjacency& a, const torch::Tensor& h, bool relu) {
  if (h.dim() != 2 || h.size(0) != a.n) throw Error("graph product: features do not match the adjacency");
  if (!a.row_ptr.defined() || !OnCpuAsFloat(h)) {
    const torch::Tensor y = torch::mm(a.coo, h);
    return relu ? torch::relu(y) : y;
  }
  return GraphProductFunction::apply(h, a.row_ptr, a.cols, a.values, a.t_row_ptr, a.t_cols, a.t_values, relu);
}

torch::Tensor LinearGraphRelu(const GraphAdjacency& a, const torch::Tensor& h, const torch::Tensor& w,
                              const torch::Tensor& b) {
  if (h.dim() != 2 || h.size(0) != a.n) throw Error("graph layer: features do not match the adjacency");
  if (!a.row_ptr.defined() || !OnCpuAsFloat(h)) return GraphProduct(a, torch::addmm(b, h, w.t()), true);
  return LinearGraphReluFunction::apply(h, w, b, a.row_ptr, a.cols, a.values, a.t_row_ptr, a.t_cols, a.t_values);
}

torch::Tensor LinearRelu(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  if (!OnCpuAsFloat(x)) return torch::relu(torch::addmm(b, x, w.t()));
  return LinearReluFunction::apply(x, w, b);
}

torch::Tensor LinearReluDot(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b, const torch::Tensor& u,
                            const torch::Tensor& d) {
  if (!OnCpuAsFloat(x)) return torch::mv(torch::relu(torch::addmm(b, x, w.t())), u) + d;
  return LinearReluDotFunction::apply(x, w, b, u, d);
}

namespace {
void CheckRowDotShapes(const torch::Tensor& a, const torch::Tensor& k) {
  if (a.dim() != 3 || k.dim() != 3 || a.size(0) != k.size(0) || a.size(2) != k.size(2)) {
    throw Error("batched row dots: expected [B, N, E] and [B, K, E]");
  }
}
}  // namespace

std::pair<torch::Tensor, torch::Tensor> BatchedRowDotsAndProjection(const torch::Tensor& a, const torch::Tensor& k,
                                                                    const torch::Tensor& w) {
  CheckRowDotShapes(a, k);
  if (w.dim() != 2 || w.size(1) != a.size(-1)) throw Error("row dots and projection: expected W [P, E]");
  if (!OnCpuAsFloat(a) || !OnCpuAsFloat(k) || !OnCpuAsFloat(w)) {
    return {torch::bmm(a, k.transpose(1, 2)), torch::matmul(a, w.t())};
  }
  const variable_list out = RowDotsAndProjectionFunction::apply(a, k, w);
  return {out[0], out[1]};
}

torch::Tensor AddRelu(const torch::Tensor& a, const torch::Tensor& c) {
  if (a.dim() != 3 || c.dim() != 2 || a.size(2) != c.size(1) || (a.size(0) != c.size(0) && a.size(0) != 1)) {
    throw Error("add + ReLU: expected [B|1, N, R] and [B, R]");
  }
  if (!OnCpuAsFloat(a)) return torch::relu(a + c.unsqueeze(1));
  return AddReluFunction::apply(a, c);
}

torch::Tensor RowNormalize(const torch::Tensor& h) {
  if (h.dim() != 2) throw Error("row normalise: expected a matrix");
  if (!OnCpuAsFloat(h)) {
    namespace F = torch::nn::functional;
    return F::normalize(h, F::NormalizeFuncOptions().dim(1));
  }
  return RowNormalizeFunction::apply(h);
}

void ClipAndAdamStep(torch::optim::Adam& optimizer, double clip) {
  torch::NoGradGuard no_grad;
  struct Part {
    float *p, *m, *v;
    const float* g;
    AdamConstants k;
  };
  std::vector<Part> parts;
  std::vector<int64_t> starts = {0};  // parts[i] covers [starts[i], starts[i + 1]) of all elements
  for (torch::optim::OptimizerParamGroup& group : optimizer.param_groups()) {
    const auto& o = static_cast<const torch::optim::AdamOptions&>(group.options());
    if (o.weight_decay() != 0 || o.amsgrad()) throw Error("ClipAndAdamStep: weight decay and AMSGrad are not supported");
    const auto [beta1, beta2] = o.betas();
    for (torch::Tensor& p : group.params()) {
      const torch::Tensor& g = p.grad();
      if (!g.defined()) continue;  // as Adam does: no gradient, no step
      std::unique_ptr<torch::optim::OptimizerParamState>& slot =
          optimizer.state()[c10::guts::to_string(p.unsafeGetTensorImpl())];
      if (!slot) {
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        slot = std::move(fresh);
      }
      auto& state = static_cast<torch::optim::AdamParamState&>(*slot);
      state.step(state.step() + 1);
      const double t = static_cast<double>(state.step());
      const AdamConstants k{static_cast<float>(clip), static_cast<float>(beta1), static_cast<float>(beta2),
                                         static_cast<float>(o.lr() / (1 - std::pow(beta1, t))),
                                         static_cast<float>(1 / std::sqrt(1 - std::pow(beta2, t))),
                                         static_cast<float>(o.eps())};
      torch::Tensor &m = state.exp_avg(), &v = state.exp_avg_sq();
      if (Plain(p) && Plain(g) && Plain(m) && Plain(v)) {
        parts.push_back({p.data_ptr<float>(), m.data_ptr<float>(), v.data_ptr<float>(), g.data_ptr<float>(), k});
        starts.push_back(starts.back() + p.numel());
      } else {  // another device or layout: the same update in LibTorch's operators
        const torch::Tensor gc = g.clamp(-clip, clip);
        m.mul_(beta1).add_(gc, 1 - beta1);
        v.mul_(beta2).addcmul_(gc, gc, 1 - beta2);
        p.addcdiv_(m, v.sqrt().mul_(k.inv_sqrt_correction2).add_(o.eps()), -k.step_size);
      }
    }
  }
  constexpr int64_t kGrain = 1 << 16;  // elements per task: the whole step is one parallel region
  at::parallel_for(0, starts.back(), kGrain, [&](int64_t begin, int64_t end) {
    size_t i = static_cast<size_t>(std::upper_bound(starts.begin(), starts.end(), begin) - starts.begin()) - 1;
    for (; i < parts.size() && starts[i] < end; ++i) {
      const int64_t from = std::max(begin, starts[i]) - starts[i], to = std::min(end, starts[i + 1]) - starts[i];
      const Part& q = parts[i];
      AdamUpdate(q.p + from, q.g + from, q.m + from, q.v + from, to - from, q.k);
    }
  });
  for (torch::optim::OptimizerParamGroup& group : optimizer.param_groups()) {
    for (torch::Tensor& p : group.params()) p.mutable_grad() = torch::Tensor();
  }
}

}  // namespace geomatch
