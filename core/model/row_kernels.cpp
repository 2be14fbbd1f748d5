#include "core/model/row_kernels.h"

#include <algorithm>
#include <cmath>

#include "core/hand/keypoints.h"

namespace geomatch::row_kernels {
namespace {

// The row kernels, compiled twice: for AVX2 with FMA where the CPU has them (picked at load time), and
// for the baseline x86-64 otherwise. Written over eight-float vectors, because at -O2 the compiler
// left the plain loops scalar (the graph product then ran at half LibTorch's speed).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GEOMATCH_ROW_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define GEOMATCH_ROW_KERNEL
#endif

// Eight floats as one value: AVX registers in the x86-64-v3 clone, two SSE ones otherwise.
typedef float Float8 __attribute__((vector_size(32)));
// Unaligned loads and stores (through a pointer, so that no function passes a vector by value).
#define GEOMATCH_LOAD8(p) (*reinterpret_cast<const Float8Unaligned*>(p))
typedef float Float8Unaligned __attribute__((vector_size(32), aligned(4)));
__attribute__((always_inline)) inline void Store8(float* p, const Float8* v) { __builtin_memcpy(p, v, sizeof *v); }

typedef int Int8 __attribute__((vector_size(32)));

// Eight of x's values, or 0 where `mask`'s are not positive (`mask` null: no mask). Inlined into
// each clone: a vector passed by value across targets would change the calling convention.
__attribute__((always_inline)) inline void MaskedLoad8(const float* x, const float* mask, Float8* out) {
  *out = GEOMATCH_LOAD8(x);
  if (!mask) return;
  const Int8 keep = GEOMATCH_LOAD8(mask) > Float8{};
  *out = reinterpret_cast<Float8>(reinterpret_cast<Int8>(*out) & keep);
}
inline float Masked(float x, const float* mask) { return !mask || *mask > 0 ? x : 0.0f; }

}  // namespace

// Rows [begin, end) of out = M x for M as CSR: each row the weighted sum of x's rows, 32 columns at
// a time in registers (one store per output value), the last c % 32 one by one. With `mask`, x's
// entries count only where mask's are positive (the backward pass of a ReLU); with `relu`, the
// output is clamped at 0.
GEOMATCH_ROW_KERNEL void CsrRows(const int64_t* rp, const int64_t* col, const float* v, const float* x,
                                 const float* mask, bool relu, int64_t c, int64_t begin, int64_t end, float* out) {
  for (int64_t r = begin; r < end; ++r) {
    float* out_row = out + r * c;
    const int64_t kb = rp[r], ke = rp[r + 1];
    int64_t j = 0;
    for (; j + 32 <= c; j += 32) {
      Float8 a0 = {}, a1 = {}, a2 = {}, a3 = {};
      for (int64_t k = kb; k < ke; ++k) {
        const int64_t at = col[k] * c + j;
        const float* m = mask ? mask + at : nullptr;
        const float w = v[k];
        Float8 x0, x1, x2, x3;
        MaskedLoad8(x + at, m, &x0);
        MaskedLoad8(x + at + 8, m ? m + 8 : m, &x1);
        MaskedLoad8(x + at + 16, m ? m + 16 : m, &x2);
        MaskedLoad8(x + at + 24, m ? m + 24 : m, &x3);
        a0 += w * x0;
        a1 += w * x1;
        a2 += w * x2;
        a3 += w * x3;
      }
      if (relu) {
        const Float8 zero = {};
        a0 = a0 < zero ? zero : a0;  // NaN stays NaN, as in torch::relu
        a1 = a1 < zero ? zero : a1;
        a2 = a2 < zero ? zero : a2;
        a3 = a3 < zero ? zero : a3;
      }
      Store8(out_row + j, &a0);
      Store8(out_row + j + 8, &a1);
      Store8(out_row + j + 16, &a2);
      Store8(out_row + j + 24, &a3);
    }
    for (; j < c; ++j) {
      float sum = 0;
      for (int64_t k = kb; k < ke; ++k) sum += v[k] * Masked(x[col[k] * c + j], mask ? mask + col[k] * c + j : nullptr);
      out_row[j] = relu ? std::max(sum, 0.0f) : sum;
    }
  }
}

// Rows [begin, end) of a gradient masked where y > 0 (a ReLU's backward pass) into out, and their
// column sums added to sums[c] in row order. The gradient is g's rows, or with `scale` the outer
// product scale[r] g[0..c) (the backward pass of a product with the vector g); then, with
// `scaled_y_sums`, the sums of scale[r] y[r] are added to it as well (that vector's gradient).
GEOMATCH_ROW_KERNEL void MaskRowsAndSum(const float* g, const float* scale, const float* y, int64_t c, int64_t begin,
                                        int64_t end, float* out, float* sums, float* scaled_y_sums) {
  for (int64_t r = begin; r < end; ++r) {
    const int64_t at = r * c;
    const float* gr = scale ? g : g + at;
    const float s_r = scale ? scale[r] : 1.0f;
    int64_t j = 0;
    for (; j + 8 <= c; j += 8) {
      Float8 m;
      MaskedLoad8(gr + j, y + at + j, &m);
      m *= s_r;
      Store8(out + at + j, &m);
      Float8 s = GEOMATCH_LOAD8(sums + j);
      s += m;
      Store8(sums + j, &s);
      if (scaled_y_sums) {
        const Float8 ys = GEOMATCH_LOAD8(scaled_y_sums + j) + s_r * GEOMATCH_LOAD8(y + at + j);
        Store8(scaled_y_sums + j, &ys);
      }
    }
    for (; j < c; ++j) {
      out[at + j] = Masked(gr[j], y + at + j) * s_r;
      sums[j] += out[at + j];
      if (scaled_y_sums) scaled_y_sums[j] += s_r * y[at + j];
    }
  }
}

// A row clamped at 0 in place, and its dot product with u (NaN stays NaN, as in torch::relu).
GEOMATCH_ROW_KERNEL float ReluDotRow(float* y, const float* u, int64_t c) {
  const Float8 zero = {};
  Float8 part = {};
  int64_t j = 0;
  for (; j + 8 <= c; j += 8) {
    Float8 v = GEOMATCH_LOAD8(y + j);
    v = v < zero ? zero : v;
    Store8(y + j, &v);
    part += v * GEOMATCH_LOAD8(u + j);
  }
  float sum = 0;
  for (; j < c; ++j) {
    y[j] = y[j] < 0.0f ? 0.0f : y[j];
    sum += y[j] * u[j];
  }
  for (int q = 0; q < 8; ++q) sum += part[q];
  return sum;
}

// y = max(a + b, 0) over one row of width c.
GEOMATCH_ROW_KERNEL void AddReluRow(const float* a, const float* b, int64_t c, float* y) {
  const Float8 zero = {};
  int64_t j = 0;
  for (; j + 8 <= c; j += 8) {
    Float8 v = GEOMATCH_LOAD8(a + j) + GEOMATCH_LOAD8(b + j);
    v = v < zero ? zero : v;
    Store8(y + j, &v);
  }
  for (; j < c; ++j) {
    const float v = a[j] + b[j];
    y[j] = v < 0.0f ? 0.0f : v;
  }
}

GEOMATCH_ROW_KERNEL void AddColumnSums(const float* x, int64_t rows, int64_t c, float* sums) {
  for (int64_t r = 0; r < rows; ++r) {
    const float* row = x + r * c;
    int64_t j = 0;
    for (; j + 8 <= c; j += 8) {
      const Float8 s = GEOMATCH_LOAD8(sums + j) + GEOMATCH_LOAD8(row + j);
      Store8(sums + j, &s);
    }
    for (; j < c; ++j) sums[j] += row[j];
  }
}

// The dot product of two rows, in eight partial sums.
GEOMATCH_ROW_KERNEL float Dot(const float* a, const float* b, int64_t c) {
  Float8 part = {};
  int64_t j = 0;
  for (; j + 8 <= c; j += 8) part += GEOMATCH_LOAD8(a + j) * GEOMATCH_LOAD8(b + j);
  float sum = 0;
  for (; j < c; ++j) sum += a[j] * b[j];
  for (int q = 0; q < 8; ++q) sum += part[q];
  return sum;
}

// out = (g - y dot) scale, elementwise over a row.
GEOMATCH_ROW_KERNEL void ScaledResidual(const float* g, const float* y, float dot, float scale, int64_t c, float* out) {
  int64_t j = 0;
  for (; j + 8 <= c; j += 8) {
    const Float8 o = (GEOMATCH_LOAD8(g + j) - GEOMATCH_LOAD8(y + j) * dot) * scale;
    Store8(out + j, &o);
  }
  for (; j < c; ++j) out[j] = (g[j] - y[j] * dot) * scale;
}

// out[i] = a . b_i for the k rows b_i of b [k, c]. The keypoints' rows at once in registers, any
// other k one dot product after another.
GEOMATCH_ROW_KERNEL void RowDots(const float* a, const float* b, int64_t k, int64_t c, float* out) {
  if (k != kNumKeypoints || c % 8 != 0) {
    for (int64_t i = 0; i < k; ++i) out[i] = Dot(a, b + i * c, c);
    return;
  }
  Float8 acc[kNumKeypoints] = {};
  for (int64_t j = 0; j < c; j += 8) {
    const Float8 av = GEOMATCH_LOAD8(a + j);
    for (int i = 0; i < kNumKeypoints; ++i) acc[i] += av * GEOMATCH_LOAD8(b + i * c + j);
  }
  for (int i = 0; i < kNumKeypoints; ++i) {
    float sum = 0;
    for (int q = 0; q < 8; ++q) sum += acc[i][q];
    out[i] = sum;
  }
}

// Backward of RowDots for one row: da = sum_i g_i b_i (written), db_i += g_i a (accumulated).
GEOMATCH_ROW_KERNEL void RowDotsBackward(const float* a, const float* b, const float* g, int64_t k, int64_t c,
                                         float* da, float* db) {
  int64_t j = 0;
  if (k == kNumKeypoints) {
    for (; j + 8 <= c; j += 8) {
      const Float8 av = GEOMATCH_LOAD8(a + j);
      Float8 acc = {};
      for (int i = 0; i < kNumKeypoints; ++i) {
        acc += g[i] * GEOMATCH_LOAD8(b + i * c + j);
        const Float8 d = GEOMATCH_LOAD8(db + i * c + j) + g[i] * av;
        Store8(db + i * c + j, &d);
      }
      Store8(da + j, &acc);
    }
  }
  for (; j < c; ++j) {
    float acc = 0;
    for (int64_t i = 0; i < k; ++i) {
      acc += g[i] * b[i * c + j];
      db[i * c + j] += g[i] * a[j];
    }
    da[j] = acc;
  }
}

GEOMATCH_ROW_KERNEL void AdamUpdate(float* __restrict p, const float* __restrict g, float* __restrict m,
                                    float* __restrict v, int64_t n, const AdamConstants& k) {
  const float keep1 = k.beta1, add1 = 1.0f - k.beta1, keep2 = k.beta2, add2 = 1.0f - k.beta2;
  for (int64_t i = 0; i < n; ++i) {
    const float gi = std::clamp(g[i], -k.clip, k.clip);
    const float mi = keep1 * m[i] + add1 * gi, vi = keep2 * v[i] + add2 * gi * gi;
    m[i] = mi;
    v[i] = vi;
    p[i] -= k.step_size * mi / (std::sqrt(vi) * k.inv_sqrt_correction2 + k.eps);
  }
}

}  // namespace geomatch::row_kernels
