#pragma once
// Training data and the training loop of the GeoMatch network (PROTOCOL.md "Labels",
// "Network"): samples from a grasp data set (core/data), mini-batches that may mix hands,
// rotation augmentation, Adam with value clipping, per-epoch validation metrics, checkpoints
// written atomically every epoch ("last") and at the best validation loss ("best"), resumable.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/data/catalog.h"
#include "core/data/contact_labels.h"
#include "core/data/grasp_dataset.h"
#include "core/common/rng.h"
#include "core/model/geomatch_net.h"

namespace geomatch {

// A hand as the network sees it: its rest cloud, graph and keypoint vertices.
struct NetHand {
  std::string name;
  std::string keypoints_hash;
  torch::Tensor x;                           // [M, 3] rest cloud, hand base frame
  std::vector<int64_t> row_ptr, cols;        // CSR graph
  std::vector<float> values;
  std::array<int64_t, kNumKeypoints> keypoint_vertex{};
};
struct NetObject {
  std::string name;
  torch::Tensor x;                           // [N, 3]
  Points points, normals;                    // the same points (and normals), for labels and IK
  std::vector<int64_t> row_ptr, cols;
  std::vector<float> values;
};
struct NetSample {
  int hand = 0, object = 0;                  // indices into the set's hands and objects
  ContactLabels labels;
};

// Block-diagonal sparse adjacency of graphs (NetHand or NetObject) of n vertices each.
template <typename Graph>
torch::Tensor BlockDiagonal(const std::vector<const Graph*>& graphs, int64_t n) {
  std::vector<int64_t> row_ptr = {0}, cols;
  std::vector<float> values;
  int64_t offset = 0;
  for (const Graph* g : graphs) {
    for (int64_t r = 0; r < n; ++r) {
      for (int64_t k = g->row_ptr[r]; k < g->row_ptr[r + 1]; ++k) {
        cols.push_back(g->cols[k] + offset);
        values.push_back(g->values[k]);
      }
      row_ptr.push_back(static_cast<int64_t>(cols.size()));
    }
    offset += n;
  }
  return SparseFromCsr(row_ptr, cols, values, offset);
}

// Builds a hand's network input: the first config.hand_points of its cloud at rest (the
// project's hand-cloud seed), its graph and the vertex nearest to each keypoint.
NetHand MakeNetHand(const HandModel& hand, const KeypointSet& keypoints, const std::string& keypoints_hash,
                    const ModelConfig& config);
// An object's network input from its cloud (the first config.object_points points).
NetObject MakeNetObject(const std::string& name, const PointCloud& cloud, const ModelConfig& config);

class TrainingSet {
 public:
  // Every kept grasp of the data set (of `hands`, if not empty), labelled. Hands are loaded by
  // name from `root`, keypoints from the manifest.
  TrainingSet(const GraspDataset& dataset, const DataRoot& root, const ModelConfig& config,
              const std::vector<std::string>& hands = {});
  const std::vector<NetHand>& hands() const { return hands_; }
  const std::vector<NetObject>& objects() const { return objects_; }
  const std::vector<NetSample>& samples() const { return samples_; }
  const std::string& dataset_id() const { return dataset_id_; }
  // Hands whose contact labels came from the data set's label cache (the rest were computed).
  int cached_label_hands() const { return cached_label_hands_; }
  // Samples i in `indices`, optionally rotated by small random angles (PROTOCOL augmentation).
  GraphBatch Batch(const std::vector<int>& indices, bool augment, Rng* rng) const;

 private:
  std::vector<std::unique_ptr<HandModel>> models_;
  std::vector<NetHand> hands_;
  std::vector<NetObject> objects_;
  std::vector<NetSample> samples_;
  std::string dataset_id_;
  int cached_label_hands_ = 0;
  ModelConfig config_;
};

struct EpochMetrics {
  int epoch = 0;
  double train_loss = 0, val_loss = 0;
  double precision = 0, recall = 0;   // of P_F >= 0.5 against the contact map, validation
  double top1_error = 0;              // m: argmax P_F vertex to the true contact, keypoints in contact
  double random_top1_error = 0;       // m: the same for a uniformly random vertex (baseline)
  // Rank of the true contact vertex among the N, as a fraction of the others scored above it
  // (0: the best scored, 0.5: chance). Unlike the top-1 error it is fair to a map with several
  // modes, which P_F must have: it sees the object and hand, never the grasp.
  double rank = 0;
  // The AR modules M_1..M_5 with teacher forcing (the true earlier contacts), keypoints in
  // contact: the arg-max vertex's distance to the true contact and the true vertex's rank.
  double ar_top1_error = 0, ar_rank = 0;
  double seconds = 0;
};
// A rank as EpochMetrics::rank counts it: `above` of the other n - 1 vertices scored higher.
inline double RankFraction(int64_t above, int64_t n) {
  return n > 1 ? static_cast<double>(above) / static_cast<double>(n - 1) : 0;
}
// Validation metrics of `net` on samples `indices` (no gradients, no augmentation).
EpochMetrics Evaluate(GeoMatchNet& net, const TrainingSet& set, const std::vector<int>& indices, int batch);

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

// Keeps the first `n` samples (in data-set order) of every hand and object among `indices`.
void LimitPerObject(const TrainingSet& set, int n, std::vector<int>* indices);

// Splits samples by object: those on `val_objects` validate; with none given, every fifth
// object (sorted by name, at least one) is held out.
void SplitByObject(const TrainingSet& set, const std::vector<std::string>& val_objects, std::vector<int>* train,
                   std::vector<int>* val);

}  // namespace geomatch
