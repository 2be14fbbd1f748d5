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
// Trains for config.epochs (from the last checkpoint's epoch when resuming); returns all epochs' metrics.
std::vector<EpochMetrics> Train(const ModelConfig& config, const TrainingSet& set, const TrainOptions& options);

}  // namespace geomatch
