#pragma once
// The checkpoint archive: a JSON header (config, hands and their keypoint hashes, data-set id,
// git revision, epoch) beside the weights and, for resuming, the optimiser state.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/model/geomatch_net.h"

namespace geomatch {

// The checkpoint header (JSON) beside the weights.
struct CheckpointHeader {
  ModelConfig config;
  std::vector<std::string> hands;
  std::map<std::string, std::string> keypoint_hashes;
  std::string dataset_id, git_revision;
  int epoch = 0;
  double best_val_loss = 0;
};
// Atomic: a temporary file renamed into place.
void SaveCheckpoint(const std::filesystem::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer,
                    const CheckpointHeader& header);
// Throws geomatch::Error naming the file for a missing, corrupt or foreign file.
CheckpointHeader ReadCheckpointHeader(const std::filesystem::path& path);
// Loads the weights (and optimizer state, if given) into a net built from the header's config.
void LoadCheckpoint(const std::filesystem::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer = nullptr);

}  // namespace geomatch
