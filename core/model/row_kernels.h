#pragma once
// The row kernels behind core/model/fused_ops.h: plain loops over float rows, written over
// eight-float vectors and compiled twice (for AVX2 with FMA where the CPU has them, picked at load
// time, and for the baseline x86-64). No torch here: the callers pass raw pointers and sizes.
#include <cstdint>

namespace geomatch::row_kernels {

// Rows [begin, end) of out = M x for M as CSR (row pointers rp, columns col, values v), x [*, c].
// With `mask`, x's entries count only where mask's are positive (the backward pass of a ReLU);
// with `relu`, the output is clamped at 0.
void CsrRows(const int64_t* rp, const int64_t* col, const float* v, const float* x, const float* mask, bool relu,
             int64_t c, int64_t begin, int64_t end, float* out);

// Rows [begin, end) of a gradient masked where y > 0 into out, and their column sums added to
// sums[c] in row order. The gradient is g's rows, or with `scale` the outer product scale[r] g;
// then, with `scaled_y_sums`, the sums of scale[r] y[r] are added to it as well.
void MaskRowsAndSum(const float* g, const float* scale, const float* y, int64_t c, int64_t begin, int64_t end,
                    float* out, float* sums, float* scaled_y_sums);

// A row clamped at 0 in place, and its dot product with u.
float ReluDotRow(float* y, const float* u, int64_t c);

// y = max(a + b, 0) over one row of width c.
void AddReluRow(const float* a, const float* b, int64_t c, float* y);

// sums[j] += x[r][j] over the rows of x [rows, c], in row order.
void AddColumnSums(const float* x, int64_t rows, int64_t c, float* sums);

// The dot product of two rows.
float Dot(const float* a, const float* b, int64_t c);

// out = (g - y dot) scale, elementwise over a row.
void ScaledResidual(const float* g, const float* y, float dot, float scale, int64_t c, float* out);

// out[i] = a . b_i for the k rows b_i of b [k, c].
void RowDots(const float* a, const float* b, int64_t k, int64_t c, float* out);

// Backward of RowDots for one row: da = sum_i g_i b_i (written), db_i += g_i a (accumulated).
void RowDotsBackward(const float* a, const float* b, const float* g, int64_t k, int64_t c, float* da, float* db);

// The constants of one Adam step for one parameter (torch::optim::Adam's formula, value clipping first).
struct AdamConstants {
  float clip;                  // gradients are clamped to [-clip, clip]
  float beta1, beta2;          // the moments' decay
  float step_size;             // lr / (1 - beta1^t)
  float inv_sqrt_correction2;  // 1 / sqrt(1 - beta2^t)
  float eps;
};
// Elements [0, n) of one parameter: g clamped, m = b1 m + (1 - b1) g, v = b2 v + (1 - b2) g^2, and
// p -= step_size m / (sqrt(v) / sqrt(1 - b2^t) + eps). g is read, not written.
void AdamUpdate(float* p, const float* g, float* m, float* v, int64_t n, const AdamConstants& k);

}  // namespace geomatch::row_kernels
