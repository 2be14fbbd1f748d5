// The network's hand-written kernels (core/model/fused_ops.h) against the LibTorch operators they
// replace: values and every input gradient, at widths that use the vector loops and their tails.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <functional>

#include "core/common/error.h"
#include "core/model/fused_ops.h"
#include "core/model/geomatch_net.h"

namespace geomatch {
namespace {

using Op = std::function<torch::Tensor(const std::vector<torch::Tensor>&)>;

double MaxDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// Runs `fused` and `reference` on copies of `inputs` (each requiring a gradient) with the same
// random output gradient; expects the outputs and each input's gradient to agree within `tol`,
// relative to the largest reference value.
void ExpectSameValuesAndGradients(const std::vector<torch::Tensor>& inputs, const Op& fused, const Op& reference,
                                  double tol, const std::string& what) {
  auto run = [&](const Op& op, torch::Tensor* out) {
    std::vector<torch::Tensor> xs;
    for (const auto& x : inputs) xs.push_back(x.clone().requires_grad_(true));
    *out = op(xs);
    torch::manual_seed(99);
    out->backward(torch::randn_like(*out));
    std::vector<torch::Tensor> grads;
    for (const auto& x : xs) grads.push_back(x.grad());
    return grads;
  };
  torch::Tensor y_fused, y_ref;
  const auto g_fused = run(fused, &y_fused), g_ref = run(reference, &y_ref);
  ASSERT_EQ(y_fused.sizes(), y_ref.sizes()) << what;
  EXPECT_LT(MaxDiff(y_fused, y_ref), tol * (1 + y_ref.abs().max().item<double>())) << what << ": values";
  for (size_t i = 0; i < inputs.size(); ++i) {
    ASSERT_TRUE(g_fused[i].defined()) << what << ": no gradient for input " << i;
    EXPECT_LT(MaxDiff(g_fused[i], g_ref[i]), tol * (1 + g_ref[i].abs().max().item<double>()))
        << what << ": gradient of input " << i;
  }
}

// A random sparse [n, n] matrix with 1 to 9 entries per row (an empty row as well), not symmetric.
torch::Tensor RandomAdjacency(int64_t n) {
  std::vector<int64_t> rows, cols;
  for (int64_t r = 0; r < n; ++r) {
    const int64_t k = r == 3 ? 0 : 1 + (r * 7) % 9;
    for (int64_t j = 0; j < k; ++j) {
      rows.push_back(r);
      cols.push_back((r * 13 + j * 31 + j * j) % n);
    }
  }
  const auto nnz = static_cast<int64_t>(rows.size());
  const torch::Tensor index = torch::stack({torch::tensor(rows), torch::tensor(cols)});
  return torch::sparse_coo_tensor(index, torch::rand({nnz}) + 0.1, {n, n}).coalesce();
}

TEST(FusedOps, GraphProductMatchesTheSparseProductWithAndWithoutReluAndItsGradient) {
  torch::manual_seed(1);
  const int64_t n = 300;
  const torch::Tensor adj = RandomAdjacency(n);
  const GraphAdjacency a(adj);
  for (int64_t width : {3, 37, 256}) {  // the first layer's width, a vector tail, the encoder's width
    for (bool relu : {false, true}) {
      ExpectSameValuesAndGradients(
          {torch::randn({n, width})}, [&](const auto& x) { return GraphProduct(a, x[0], relu); },
          [&](const auto& x) {
            const torch::Tensor y = torch::mm(adj, x[0]);
            return relu ? torch::relu(y) : y;
          },
          1e-5, "width " + std::to_string(width) + (relu ? " with ReLU" : ""));
    }
  }
  // A whole graph layer, over 1100 rows: two blocks of the bias sums and a partial one.
  const int64_t rows = 1100;
  const torch::Tensor big = RandomAdjacency(rows);
  const GraphAdjacency layer_a(big);
  ExpectSameValuesAndGradients(
      {torch::randn({rows, 37}), torch::randn({40, 37}) * 0.2, torch::randn({40})},
      [&](const auto& x) { return LinearGraphRelu(layer_a, x[0], x[1], x[2]); },
      [&](const auto& x) { return torch::relu(torch::mm(big, torch::addmm(x[2], x[0], x[1].t()))); }, 1e-5,
      "graph layer");
  EXPECT_THROW(LinearGraphRelu(layer_a, torch::randn({rows + 1, 37}), torch::randn({40, 37}), torch::randn({40})),
               Error);
  EXPECT_THROW(GraphAdjacency(torch::eye(4)), Error);                           // dense
  EXPECT_THROW(GraphProduct(a, torch::randn({n + 1, 8})), Error);                // rows do not match
}

TEST(FusedOps, SparseFromCsrIsCoalescedWhetherOrNotItsColumnsAreSorted) {
  // [[3, 2], [0, 4]] with row 0's entries in column order, and against it.
  const torch::Tensor dense = torch::tensor({3.0f, 2.0f, 0.0f, 4.0f}).reshape({2, 2});
  for (const auto& [cols, values] : std::vector<std::pair<std::vector<int64_t>, std::vector<float>>>{
           {{0, 1, 1}, {3, 2, 4}}, {{1, 0, 1}, {2, 3, 4}}}) {
    const torch::Tensor a = SparseFromCsr({0, 2, 3}, cols, values, 2);
    EXPECT_TRUE(a.is_coalesced());
    EXPECT_TRUE(torch::equal(a.to_dense(), dense));
    const torch::Tensor h = torch::randn({2, 5});
    EXPECT_LT(MaxDiff(GraphProduct(GraphAdjacency(a), h), torch::mm(dense, h)), 1e-6);
  }
}

TEST(FusedOps, RowNormalizeMatchesNormalizeIncludingAZeroRow) {
  torch::manual_seed(2);
  torch::Tensor h = torch::randn({70, 512}) * 0.3;
  h[5].zero_();  // below eps: divided by eps, no gradient through the norm
  namespace F = torch::nn::functional;
  ExpectSameValuesAndGradients(
      {h}, [](const auto& x) { return RowNormalize(x[0]); },
      [](const auto& x) { return F::normalize(x[0], F::NormalizeFuncOptions().dim(1)); }, 1e-5, "normalise");
  ExpectSameValuesAndGradients(
      {torch::randn({9, 13})}, [](const auto& x) { return RowNormalize(x[0]); },
      [](const auto& x) { return F::normalize(x[0], F::NormalizeFuncOptions().dim(1)); }, 1e-5, "width 13");
}

TEST(FusedOps, LinearReluLinearReluDotAndAddReluMatchLibTorch) {
  torch::manual_seed(3);
  // 1100 rows: two bias blocks of 512 and a partial one.
  const std::vector<torch::Tensor> linear = {torch::randn({1100, 67}), torch::randn({36, 67}) * 0.2, torch::randn({36})};
  ExpectSameValuesAndGradients(
      linear, [](const auto& x) { return LinearRelu(x[0], x[1], x[2]); },
      [](const auto& x) { return torch::relu(torch::addmm(x[2], x[0], x[1].t())); }, 1e-5, "linear + ReLU");
  std::vector<torch::Tensor> dot = linear;
  dot.push_back(torch::randn({36}));
  dot.push_back(torch::randn({1}));
  ExpectSameValuesAndGradients(
      dot, [](const auto& x) { return LinearReluDot(x[0], x[1], x[2], x[3], x[4]); },
      [](const auto& x) { return torch::mv(torch::relu(torch::addmm(x[2], x[0], x[1].t())), x[3]) + x[4]; }, 1e-5,
      "linear + ReLU + output layer");
  for (int64_t a_batch : {4, 1}) {  // per sample, and one object shared by the batch (inference)
    ExpectSameValuesAndGradients(
        {torch::randn({a_batch, 50, 20}), torch::randn({4, 20})}, [](const auto& x) { return AddRelu(x[0], x[1]); },
        [](const auto& x) { return torch::relu(x[0] + x[1].unsqueeze(1)); }, 1e-5,
        "add + ReLU, batch " + std::to_string(a_batch));
  }
  EXPECT_THROW(AddRelu(torch::randn({3, 5, 4}), torch::randn({2, 4})), Error);
}

TEST(FusedOps, RowDotsAndProjectionMatchTheProductsTheyReplace) {
  torch::manual_seed(4);
  // The P_F logits and the object's projection together; both outputs carry a gradient back.
  auto both = [](const std::pair<torch::Tensor, torch::Tensor>& y) {
    return torch::cat({y.first.flatten(), y.second.flatten()});
  };
  // Six keypoints (the register path) over 1100 vertices (two blocks and a part), and other shapes
  // (the generic path, a width with a tail).
  for (const auto& [n, k, e] : std::vector<std::array<int64_t, 3>>{{1100, 6, 64}, {30, 6, 13}, {40, 3, 24}}) {
    ExpectSameValuesAndGradients(
        {torch::randn({2, n, e}), torch::randn({2, k, e}), torch::randn({12, e})},
        [&](const auto& x) { return both(BatchedRowDotsAndProjection(x[0], x[1], x[2])); },
        [&](const auto& x) { return both({torch::bmm(x[0], x[1].transpose(1, 2)), torch::matmul(x[0], x[2].t())}); },
        1e-5, "N " + std::to_string(n) + ", K " + std::to_string(k) + ", E " + std::to_string(e));
  }
  EXPECT_THROW(BatchedRowDotsAndProjection(torch::randn({2, 5, 4}), torch::randn({3, 6, 4}), torch::randn({3, 4})),
               Error);
  EXPECT_THROW(BatchedRowDotsAndProjection(torch::randn({2, 5, 4}), torch::randn({2, 6, 4}), torch::randn({3, 5})),
               Error);
}

TEST(FusedOps, NanStaysNanAsInLibTorch) {
  const GraphAdjacency identity(torch::eye(2).to_sparse());
  const torch::Tensor nan = torch::full({2, 40}, NAN);
  EXPECT_TRUE(std::isnan(GraphProduct(identity, nan, true)[0][0].item<float>()));
  EXPECT_TRUE(std::isnan(LinearRelu(nan, torch::ones({3, 40}), torch::zeros({3}))[0][0].item<float>()));
  EXPECT_TRUE(std::isnan(AddRelu(torch::full({1, 2, 3}, NAN), torch::zeros({2, 3}))[1][1][1].item<float>()));
  EXPECT_TRUE(std::isnan(
      LinearReluDot(nan, torch::ones({3, 40}), torch::zeros({3}), torch::ones({3}), torch::zeros({1}))[1].item<float>()));
  EXPECT_TRUE(std::isnan(LinearGraphRelu(identity, nan, torch::ones({3, 40}), torch::zeros({3}))[0][0].item<float>()));
  EXPECT_TRUE(std::isnan(RowNormalize(nan)[1][7].item<float>()));
}

// The training step's optimiser against LibTorch's clip_grad_value_ and Adam: five steps on
// parameters of several sizes (one of them 3 x 70000, so the pass splits across tasks within a
// parameter) with gradients partly beyond the clip, one parameter without a gradient; the
// parameters and Adam's state agree, and the gradients are released.
TEST(FusedOps, ClipAndAdamStepMatchesLibTorchsClipAndAdam) {
  torch::manual_seed(5);
  const std::vector<std::vector<int64_t>> shapes = {{256, 67}, {5}, {3, 70000}, {1}, {7, 3}};
  std::vector<torch::Tensor> ours, theirs, start;
  for (const auto& s : shapes) {
    const torch::Tensor p = torch::randn(s);
    start.push_back(p.clone());
    ours.push_back(p.clone().requires_grad_(true));
    theirs.push_back(p.clone().requires_grad_(true));
  }
  const auto options = torch::optim::AdamOptions(1e-3).betas({0.9, 0.99});
  torch::optim::Adam ours_adam(ours, options), theirs_adam(theirs, options);
  const double clip = 0.8;
  for (int step = 0; step < 5; ++step) {
    for (size_t i = 0; i < shapes.size(); ++i) {
      if (i == 3) continue;  // never gets a gradient: neither optimiser moves it
      const torch::Tensor g = 2 * torch::randn(shapes[i]);
      ours[i].mutable_grad() = g.clone();
      theirs[i].mutable_grad() = g.clone();
    }
    ClipAndAdamStep(ours_adam, clip);
    torch::nn::utils::clip_grad_value_(theirs, clip);
    theirs_adam.step();
    for (const torch::Tensor& p : ours) EXPECT_FALSE(p.grad().defined());
  }
  for (size_t i = 0; i < shapes.size(); ++i) {
    EXPECT_LT(MaxDiff(ours[i], theirs[i]), 1e-6) << "parameter " << i;
    const std::string key = c10::guts::to_string(ours[i].unsafeGetTensorImpl());
    if (i == 3) {
      EXPECT_EQ(ours_adam.state().count(key), 0u);
      continue;
    }
    const auto& a = static_cast<const torch::optim::AdamParamState&>(*ours_adam.state().at(key));
    const auto& b = static_cast<const torch::optim::AdamParamState&>(
        *theirs_adam.state().at(c10::guts::to_string(theirs[i].unsafeGetTensorImpl())));
    EXPECT_EQ(a.step(), 5);
    EXPECT_EQ(a.step(), b.step());
    EXPECT_LT(MaxDiff(a.exp_avg(), b.exp_avg()), 1e-6) << "parameter " << i;
    EXPECT_LT(MaxDiff(a.exp_avg_sq(), b.exp_avg_sq()), 1e-6) << "parameter " << i;
  }
  // Five steps of lr 1e-3 move a parameter by about 5e-3; the one without a gradient stays.
  EXPECT_GT(MaxDiff(ours[0], start[0]), 1e-3);
  EXPECT_EQ(MaxDiff(ours[3], start[3]), 0);
  torch::optim::Adam decaying(ours, torch::optim::AdamOptions(1e-3).weight_decay(0.1));
  EXPECT_THROW(ClipAndAdamStep(decaying, clip), Error);
}

}  // namespace
}  // namespace geomatch
