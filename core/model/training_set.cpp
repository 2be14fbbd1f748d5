#include "core/model/training_set.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

// A small random rotation: angle ~ N(0, sigma) clipped at +-clip about each of x, y, z.
torch::Tensor SmallRotation(Rng& rng, double sigma, double clip) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int axis = 0; axis < 3; ++axis) {
    const double angle = std::clamp(sigma * rng.Normal(), -clip, clip);
    R = Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * R;
  }
  torch::Tensor t = torch::empty({3, 3}, torch::kFloat32);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t[r][c] = static_cast<float>(R(r, c));
  }
  return t;
}

}  // namespace

TrainingSet::TrainingSet(const GraspDataset& dataset, const DataRoot& root, const ModelConfig& config,
                         const std::vector<std::string>& hands)
    : dataset_id_(dataset.manifest().id), config_(config) {
  std::map<std::string, int> hand_index, object_index;
  std::vector<KeypointSet> keypoint_sets;
  for (const auto& [name, mh] : dataset.manifest().hands) {
    if (!hands.empty() && std::find(hands.begin(), hands.end(), name) == hands.end()) continue;
    const std::string ref = mh.source.empty() ? name : ResolveHandRef(mh.source, dataset.dir() / "manifest.json");
    models_.push_back(std::make_unique<HandModel>(LoadHand(ref, root)));
    keypoint_sets.push_back(KeypointsFromJson(mh.keypoints, *models_.back(), dataset.dir().string() + " manifest"));
    hand_index[name] = static_cast<int>(hands_.size());
    hands_.push_back(MakeNetHand(*models_.back(), keypoint_sets.back(), mh.keypoints_hash, config));
  }
  for (const std::string& h : hands) {
    if (!hand_index.count(h)) throw Error("data set " + dataset.dir().string() + " has no hand '" + h + "'");
  }
  std::vector<std::unique_ptr<KdTree>> trees;
  std::vector<std::vector<std::pair<int, const GraspRecord*>>> by_hand(hands_.size());  // sample index, record
  for (const GraspRecord& r : dataset.records()) {
    if (!r.kept || !hand_index.count(r.hand)) continue;
    if (!object_index.count(r.object)) {
      object_index[r.object] = static_cast<int>(objects_.size());
      objects_.push_back(MakeNetObject(r.object, dataset.Cloud(r.object), config));
      trees.push_back(std::make_unique<KdTree>(objects_.back().points));
    }
    NetSample s;
    s.hand = hand_index[r.hand];
    s.object = object_index[r.object];
    by_hand[s.hand].emplace_back(static_cast<int>(samples_.size()), &r);
    samples_.push_back(std::move(s));
  }
  if (samples_.empty()) throw Error("data set " + dataset.dir().string() + " has no kept grasps to train on");
  // Labels per hand, cached in the data set (<dir>/labels/<hand>-n<points>.bin) under a key of
  // everything they depend on.
  for (size_t h = 0; h < hands_.size(); ++h) {
    const auto& items = by_hand[h];
    std::ostringstream key;
    key.precision(17);
    key << dataset.manifest().id << ' ' << hands_[h].name << ' ' << hands_[h].keypoints_hash << ' '
        << config.object_points << ' ' << kProximityPoints << ' ' << kContactThreshold << '\n';
    for (const auto& [index, r] : items) {
      key << r->object << ' ' << r->attempt;
      for (Eigen::Index d = 0; d < r->q.size(); ++d) key << ' ' << r->q[d];
      key << '\n';
    }
    const HandModel& model = *models_[h];
    bool cached = false;
    const std::vector<ContactLabels> labels = CachedContactLabels(
        dataset.dir() / "labels" / (hands_[h].name + "-n" + std::to_string(config.object_points) + ".bin"),
        HashText(key.str()), static_cast<int>(items.size()), [&](int i) {
          const auto& [index, r] = items[i];
          return ComputeContactLabels(*trees[samples_[index].object],
                                      KeypointPositions(model, keypoint_sets[h], LinkTransforms(model, r->q)));
        },
        &cached);
    cached_label_hands_ += cached;
    for (size_t i = 0; i < items.size(); ++i) samples_[items[i].first].labels = labels[i];
  }
}

GraphBatch TrainingSet::Batch(const std::vector<int>& indices, bool augment, Rng* rng) const {
  const int64_t b = static_cast<int64_t>(indices.size());
  const int64_t n = config_.object_points, m = config_.hand_points;
  GraphBatch batch;
  std::vector<torch::Tensor> ox, hx;
  std::vector<const NetObject*> og;
  std::vector<const NetHand*> hg;
  batch.keypoints = torch::empty({b, kNumKeypoints}, torch::kLong);
  batch.contacts = torch::empty({b, kNumKeypoints}, torch::kLong);
  batch.labels = torch::zeros({b, n, kNumKeypoints}, torch::kFloat32);
  auto kp = batch.keypoints.accessor<int64_t, 2>();
  auto ct = batch.contacts.accessor<int64_t, 2>();
  auto lb = batch.labels.accessor<float, 3>();
  for (int64_t s = 0; s < b; ++s) {
    const NetSample& sample = samples_[indices[s]];
    const NetObject& object = objects_[sample.object];
    const NetHand& hand = hands_[sample.hand];
    torch::Tensor o = object.x, h = hand.x;
    if (augment) {
      o = torch::mm(o, SmallRotation(*rng, config_.augment_sigma, config_.augment_clip).t());
      h = torch::mm(h, SmallRotation(*rng, config_.augment_sigma, config_.augment_clip).t());
    }
    ox.push_back(o);
    hx.push_back(h);
    og.push_back(&object);
    hg.push_back(&hand);
    for (int i = 0; i < kNumKeypoints; ++i) {
      kp[s][i] = hand.keypoint_vertex[i];
      ct[s][i] = sample.labels.nearest[i];
      if (!sample.labels.in_contact[i]) continue;
      for (int v : sample.labels.proximity[i]) lb[s][v][i] = 1;
    }
  }
  batch.object_x = torch::stack(ox);
  batch.hand_x = torch::stack(hx);
  batch.object_adj = BlockDiagonal(og, n);
  batch.hand_adj = BlockDiagonal(hg, m);
  return batch;
}

void SplitByObject(const TrainingSet& set, const std::vector<std::string>& val_objects, std::vector<int>* train,
                   std::vector<int>* val) {
  std::set<int> held;
  std::vector<std::pair<std::string, int>> names;
  for (size_t o = 0; o < set.objects().size(); ++o) names.emplace_back(set.objects()[o].name, static_cast<int>(o));
  std::sort(names.begin(), names.end());
  if (val_objects.empty()) {
    for (size_t k = 0; k < names.size(); k += 5) held.insert(names[k].second);
    if (names.size() < 2) held.clear();  // one object: nothing to hold out
  } else {
    for (const std::string& v : val_objects) {
      const auto it = std::find_if(names.begin(), names.end(), [&](const auto& n) { return n.first == v; });
      if (it == names.end()) throw Error("validation object '" + v + "' has no grasps in the data set");
      held.insert(it->second);
    }
  }
  for (size_t i = 0; i < set.samples().size(); ++i) {
    (held.count(set.samples()[i].object) ? val : train)->push_back(static_cast<int>(i));
  }
}

void LimitPerObject(const TrainingSet& set, int n, std::vector<int>* indices) {
  std::map<std::pair<int, int>, int> seen;
  std::vector<int> kept;
  for (int i : *indices) {
    const NetSample& s = set.samples()[i];
    if (seen[{s.hand, s.object}]++ < n) kept.push_back(i);
  }
  *indices = std::move(kept);
}

}  // namespace geomatch
