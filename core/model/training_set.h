#pragma once
// Training data of the GeoMatch network (docs/PROTOCOL.md, "Contact labels" and "Training"):
// every kept grasp of a data set (core/data) labelled, the objects' and hands' network inputs,
// mini-batches that may mix hands with rotation augmentation, and the object-wise split.
#include <memory>
#include <string>
#include <vector>

#include "core/common/rng.h"
#include "core/data/catalog.h"
#include "core/data/contact_labels.h"
#include "core/data/grasp_dataset.h"
#include "core/model/net_inputs.h"

namespace geomatch {

struct NetSample {
  int hand = 0, object = 0;                  // indices into the set's hands and objects
  ContactLabels labels;
};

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
  // Samples i in `indices`, optionally rotated by small random angles (docs/PROTOCOL.md, "Training").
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

// Keeps the first `n` samples (in data-set order) of every hand and object among `indices`.
void LimitPerObject(const TrainingSet& set, int n, std::vector<int>* indices);

// Splits samples by object: those on `val_objects` validate; with none given, every fifth
// object (sorted by name, at least one) is held out.
void SplitByObject(const TrainingSet& set, const std::vector<std::string>& val_objects, std::vector<int>* train,
                   std::vector<int>* val);

}  // namespace geomatch
