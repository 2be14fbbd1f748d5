#include "core/model/contact_metrics.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace geomatch {

EpochMetrics ContactMetrics(GeoMatchNet& net, const TrainingSet& set, const std::vector<int>& indices, int batch_size) {
  torch::NoGradGuard no_grad;
  net->eval();
  const torch::Device device = net->parameters().front().device();
  EpochMetrics m;
  double loss = 0, tp = 0, fp = 0, fn = 0, top1 = 0, random_top1 = 0, rank = 0, ar_top1 = 0, ar_rank = 0;
  int contacts = 0, ar_contacts = 0, batches = 0;
  Rng rng(12345);
  for (size_t start = 0; start < indices.size(); start += batch_size) {
    const std::vector<int> chunk(indices.begin() + start,
                                 indices.begin() + std::min(indices.size(), start + static_cast<size_t>(batch_size)));
    const GraphBatch batch = set.Batch(chunk, false, nullptr).To(device);
    const auto out = net->Forward(batch);
    loss += GeoMatchLoss(out, batch, net->config()).total.item<double>();
    ++batches;
    const torch::Tensor predicted = torch::sigmoid(out.likelihood) >= 0.5;
    const torch::Tensor truth = batch.labels > 0.5;
    tp += (predicted & truth).sum().item<double>();
    fp += (predicted & ~truth).sum().item<double>();
    fn += (~predicted & truth).sum().item<double>();
    const torch::Tensor likelihood = out.likelihood.cpu().contiguous();  // [B, N, 6]
    std::vector<torch::Tensor> ar;                                       // M_1..M_5: 5 x [B, N]
    for (const torch::Tensor& t : out.ar) ar.push_back(t.cpu().contiguous());
    const auto lk = likelihood.accessor<float, 3>();
    const int64_t n = likelihood.size(1);
    for (size_t s = 0; s < chunk.size(); ++s) {
      const NetSample& sample = set.samples()[chunk[s]];
      const Points& p = set.objects()[sample.object].points;
      for (int i = 0; i < kNumKeypoints; ++i) {
        if (!sample.labels.in_contact[i]) continue;
        const int truth_v = sample.labels.nearest[i];
        const Eigen::Vector3d truth_p = p.row(truth_v).transpose();
        // The arg-max and the true vertex's rank of a score column.
        auto score = [&](auto&& at, double* top1_sum, double* rank_sum) {
          int64_t best = 0, above = 0;
          for (int64_t v = 0; v < n; ++v) {
            if (at(v) > at(best)) best = v;
            above += at(v) > at(truth_v);
          }
          *top1_sum += (p.row(best).transpose() - truth_p).norm();
          *rank_sum += RankFraction(above, n);
        };
        score([&](int64_t v) { return lk[s][v][i]; }, &top1, &rank);
        random_top1 += (p.row(rng.UniformInt(static_cast<int>(p.rows()))).transpose() - truth_p).norm();
        ++contacts;
        if (i > 0) {
          const float* a = ar[i - 1].data_ptr<float>() + static_cast<int64_t>(s) * n;
          score([&](int64_t v) { return a[v]; }, &ar_top1, &ar_rank);
          ++ar_contacts;
        }
      }
    }
  }
  net->train();
  m.val_loss = batches ? loss / batches : 0;
  m.precision = tp + fp > 0 ? tp / (tp + fp) : 0;
  m.recall = tp + fn > 0 ? tp / (tp + fn) : 0;
  m.top1_error = contacts ? top1 / contacts : 0;
  m.random_top1_error = contacts ? random_top1 / contacts : 0;
  m.rank = contacts ? rank / contacts : 0;
  m.ar_top1_error = ar_contacts ? ar_top1 / ar_contacts : 0;
  m.ar_rank = ar_contacts ? ar_rank / ar_contacts : 0;
  return m;
}

}  // namespace geomatch
