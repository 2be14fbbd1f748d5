#include "core/model/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/model/fused_ops.h"

#ifndef GEOMATCH_GIT_REVISION
#define GEOMATCH_GIT_REVISION "unknown"
#endif

namespace geomatch {
namespace fs = std::filesystem;

namespace {

// The metrics of epochs 1..last_epoch from a run's history.json (resuming).
std::vector<EpochMetrics> ReadHistory(const fs::path& history_file, int last_epoch) {
  std::vector<EpochMetrics> history;
  if (!fs::exists(history_file)) return history;
  for (const auto& e : ReadJsonFile(history_file)) {
    if (JsonInteger<int>(e.at("epoch")) > last_epoch) break;
    EpochMetrics m;
    m.epoch = e.at("epoch");
    m.train_loss = e.at("train_loss");
    m.val_loss = e.at("val_loss");
    m.precision = e.at("precision");
    m.recall = e.at("recall");
    m.top1_error = e.at("top1_error_m");
    m.random_top1_error = e.at("random_top1_error_m");
    m.seconds = e.at("seconds");
    m.rank = e.value("rank", 0.0);  // runs from before these columns
    m.ar_top1_error = e.value("ar_top1_error_m", 0.0);
    m.ar_rank = e.value("ar_rank", 0.0);
    history.push_back(m);
  }
  return history;
}

// history.json and log.csv of every epoch so far, each written atomically.
void WriteHistory(const fs::path& out, const std::vector<EpochMetrics>& history) {
  nlohmann::json rows = nlohmann::json::array();
  for (const EpochMetrics& e : history) {
    rows.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"val_loss", e.val_loss},
                    {"precision", e.precision}, {"recall", e.recall}, {"top1_error_m", e.top1_error},
                    {"random_top1_error_m", e.random_top1_error}, {"rank", e.rank},
                    {"ar_top1_error_m", e.ar_top1_error}, {"ar_rank", e.ar_rank}, {"seconds", e.seconds}});
  }
  WriteJsonFileAtomically(out / "history.json", rows);
  std::string csv =
      "epoch,train_loss,val_loss,precision,recall,top1_error_m,random_top1_error_m,rank,ar_top1_error_m,ar_rank,"
      "seconds\n";
  for (const EpochMetrics& e : history) {
    char line[256];
    std::snprintf(line, sizeof line, "%d,%.6g,%.6g,%.4f,%.4f,%.5f,%.5f,%.4f,%.5f,%.4f,%.2f\n", e.epoch, e.train_loss,
                  e.val_loss, e.precision, e.recall, e.top1_error, e.random_top1_error, e.rank, e.ar_top1_error,
                  e.ar_rank, e.seconds);
    csv += line;
  }
  WriteTextAtomically(out / "log.csv", csv);
}

}  // namespace

std::vector<EpochMetrics> Train(const ModelConfig& config, const TrainingSet& set, const TrainOptions& options) {
  if (options.train.empty()) throw Error("no training samples");
  fs::create_directories(options.out);
  torch::manual_seed(config.seed);
  GeoMatchNet net(config);
  const torch::Device device = TrainingDevice();
  net->to(device);
  torch::optim::Adam optimizer(net->parameters(),
                               torch::optim::AdamOptions(config.lr).betas({config.beta1, config.beta2}));
  CheckpointHeader header;
  header.config = config;
  for (const NetHand& h : set.hands()) {
    header.hands.push_back(h.name);
    header.keypoint_hashes[h.name] = h.keypoints_hash;
  }
  header.dataset_id = set.dataset_id();
  header.git_revision = GEOMATCH_GIT_REVISION;
  header.best_val_loss = std::numeric_limits<double>::infinity();
  const fs::path last = options.out / "last.pt", best = options.out / "best.pt", history_file = options.out / "history.json";
  std::vector<EpochMetrics> history;
  int start_epoch = 0;
  if (options.resume && fs::exists(last)) {
    const CheckpointHeader previous = ReadCheckpointHeader(last);
    // More epochs may be asked for; everything else must match.
    nlohmann::json was = ToJson(previous.config), now = ToJson(config);
    was.erase("epochs");
    now.erase("epochs");
    if (was != now || previous.hands != header.hands || previous.dataset_id != header.dataset_id) {
      ThrowFileError(last, "was trained with other settings, hands or data; use another --out");
    }
    LoadCheckpoint(last, net, &optimizer);
    start_epoch = previous.epoch;
    header.best_val_loss = previous.best_val_loss;
    history = ReadHistory(history_file, start_epoch);
  }
  if (start_epoch == 0 && !options.init.empty()) LoadCheckpoint(options.init, net);  // same sizes, or a clear error
  net->train();
  for (int epoch = start_epoch; epoch < config.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    // Shuffle and augmentation drawn from (seed, epoch): a resumed run repeats them exactly.
    Rng rng(config.seed * 1000003ull + static_cast<uint64_t>(epoch));
    std::vector<int> order = options.train;
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.UniformInt(static_cast<int>(i))]);
    const int batches = static_cast<int>((order.size() + config.batch - 1) / config.batch);
    double train_loss = 0;
    for (int b = 0; b < batches; ++b) {
      const std::vector<int> chunk(order.begin() + b * config.batch,
                                   order.begin() + std::min<size_t>(order.size(), static_cast<size_t>((b + 1) * config.batch)));
      const GraphBatch batch = set.Batch(chunk, true, &rng).To(device);
      const LossTerms loss = GeoMatchLoss(net->Forward(batch), batch, config);
      loss.total.backward();
      ClipAndAdamStep(optimizer, config.clip);
      const double value = loss.total.item<double>();
      train_loss += value;
      if (options.on_batch) options.on_batch(epoch, b + 1, batches, value);
    }
    EpochMetrics m = options.val.empty() ? EpochMetrics{} : ContactMetrics(net, set, options.val, config.batch);
    m.epoch = epoch + 1;
    m.train_loss = train_loss / batches;
    m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    history.push_back(m);
    header.epoch = epoch + 1;
    const double score = options.val.empty() ? m.train_loss : m.val_loss;
    const bool improved = score < header.best_val_loss;
    if (improved) header.best_val_loss = score;
    // best.pt first: a kill between the two writes leaves last.pt one epoch behind, never ahead.
    if (improved) SaveCheckpoint(best, net, nullptr, header);
    WriteHistory(options.out, history);
    SaveCheckpoint(last, net, &optimizer, header);
    if (options.on_epoch) options.on_epoch(m);
  }
  return history;
}

}  // namespace geomatch
