#pragma once
// The training loop of the GeoMatch network (docs/PROTOCOL.md, "Training"): Adam with value
// clipping over TrainingSet batches, per-epoch validation metrics, checkpoints written atomically
// every epoch ("last") and at the best validation loss ("best"), resumable.
#include <filesystem>
#include <functional>
#include <vector>

#include "core/model/checkpoint.h"
#include "core/model/contact_metrics.h"
#include "core/model/training_set.h"

namespace geomatch {

struct TrainOptions {
  std::filesystem::path out;                 // run folder: last.pt, best.pt, log.csv
  std::vector<int> train, val;               // sample indices
  bool resume = true;                        // continue from out/last.pt when it is there
  std::filesystem::path init;                // else, if set, start from this checkpoint's weights (fine-tuning)
  // Called after every batch (epoch, batch, batches) and every epoch.
  std::function<void(int, int, int, double)> on_batch;
  std::function<void(const EpochMetrics&)> on_epoch;
};
// One optimiser step of training: every gradient clamped to [-clip, clip], then Adam's update with
// torch::optim::Adam's formula, options and state (so checkpoints keep its format). On the CPU it
// is one parallel pass over all parameters: LibTorch's clamp and Adam took about ten operators,
// each a parallel region, per parameter (22-26 ms a step at the paper preset with 2 threads, 5 ms
// with 1). The gradients are released afterwards, so the next backward pass writes them instead of
// adding them to zeros. Throws geomatch::Error for weight decay or AMSGrad, which it does not do.
void ClipAndAdamStep(torch::optim::Adam& optimizer, double clip);

// Trains for config.epochs (from the last checkpoint's epoch when resuming); returns all epochs' metrics.
std::vector<EpochMetrics> Train(const ModelConfig& config, const TrainingSet& set, const TrainOptions& options);

}  // namespace geomatch
