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
#include "core/geometry/kd_tree.h"
#include "core/geometry/knn_graph.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"

#ifndef GEOMATCH_GIT_REVISION
#define GEOMATCH_GIT_REVISION "unknown"
#endif

namespace geomatch {
namespace fs = std::filesystem;

namespace {

constexpr const char* kCheckpointFormat = "geomatch-model-1";

void ToCsr(const SparseGraph& g, std::vector<int64_t>* row_ptr, std::vector<int64_t>* cols, std::vector<float>* values) {
  row_ptr->assign(1, 0);
  for (int r = 0; r < g.rows(); ++r) {
    for (SparseGraph::InnerIterator it(g, r); it; ++it) {
      cols->push_back(it.col());
      values->push_back(it.value());
    }
    row_ptr->push_back(static_cast<int64_t>(cols->size()));
  }
}

torch::Tensor ToTensor(const Points& p) {
  torch::Tensor t = torch::empty({p.rows(), 3}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (int i = 0; i < p.rows(); ++i) {
    for (int k = 0; k < 3; ++k) a[i][k] = static_cast<float>(p(i, k));
  }
  return t;
}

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

nlohmann::json HeaderToJson(const CheckpointHeader& h) {
  return {{"format", kCheckpointFormat},   {"config", ToJson(h.config)},   {"hands", h.hands},
          {"keypoint_hashes", h.keypoint_hashes}, {"dataset_id", h.dataset_id}, {"git_revision", h.git_revision},
          {"epoch", h.epoch},              {"best_val_loss", h.best_val_loss}};
}

}  // namespace

NetHand MakeNetHand(const HandModel& hand, const KeypointSet& keypoints, const std::string& keypoints_hash,
                    const ModelConfig& config) {
  NetHand h;
  h.name = hand.name();
  h.keypoints_hash = keypoints_hash;
  const auto T = LinkTransforms(hand, RestPose(hand));
  const PointCloud cloud = HandCloudInWorld(SampleHandCloud(hand, RestPose(hand), config.hand_points, kHandCloudSeed), T);
  h.x = ToTensor(cloud.points);
  ToCsr(BuildKnnGraph(cloud.points), &h.row_ptr, &h.cols, &h.values);
  const KdTree tree(cloud.points);
  const auto points = KeypointPositions(hand, keypoints, T);
  for (int i = 0; i < kNumKeypoints; ++i) h.keypoint_vertex[i] = tree.NearestOne(points.row(i).transpose());
  return h;
}

NetObject MakeNetObject(const std::string& name, const PointCloud& cloud, const ModelConfig& config) {
  if (cloud.Size() < config.object_points) {
    throw Error("object '" + name + "' has " + std::to_string(cloud.Size()) + " cloud points, the model needs " +
                std::to_string(config.object_points));
  }
  NetObject o;
  o.name = name;
  o.points = cloud.points.topRows(config.object_points);
  o.normals = cloud.HasNormals() ? Points(cloud.normals.topRows(config.object_points)) : Points::Zero(config.object_points, 3);
  o.x = ToTensor(o.points);
  ToCsr(BuildKnnGraph(o.points), &o.row_ptr, &o.cols, &o.values);
  return o;
}

TrainingSet::TrainingSet(const GraspDataset& dataset, const DataRoot& root, const ModelConfig& config,
                         const std::vector<std::string>& hands)
    : dataset_id_(dataset.manifest().id), config_(config) {
  std::map<std::string, int> hand_index, object_index;
  std::vector<KeypointSet> keypoint_sets;
  for (const auto& [name, mh] : dataset.manifest().hands) {
    if (!hands.empty() && std::find(hands.begin(), hands.end(), name) == hands.end()) continue;
    models_.push_back(std::make_unique<HandModel>(LoadHand(name, root)));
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

EpochMetrics Evaluate(GeoMatchNet& net, const TrainingSet& set, const std::vector<int>& indices, int batch_size) {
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

void SaveCheckpoint(const fs::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer,
                    const CheckpointHeader& header) {
  torch::serialize::OutputArchive archive, model;
  net->save(model);
  archive.write("model", model);
  if (optimizer) {
    torch::serialize::OutputArchive opt;
    optimizer->save(opt);
    archive.write("optimizer", opt);
  }
  archive.write("header", c10::IValue(HeaderToJson(header).dump()));
  const fs::path tmp = path.string() + ".tmp";
  try {
    archive.save_to(tmp.string());
  } catch (const c10::Error& e) {
    fs::remove(tmp);
    ThrowFileError(path, "cannot write the checkpoint");
  }
  fs::rename(tmp, path);
}

CheckpointHeader ReadCheckpointHeader(const fs::path& path) {
  if (!fs::exists(path)) ThrowFileError(path, "checkpoint not found");
  torch::serialize::InputArchive archive;
  c10::IValue value;
  try {
    archive.load_from(path.string());
    if (!archive.try_read("header", value) || !value.isString()) ThrowFileError(path, "is not a GeoMatch checkpoint");
  } catch (const c10::Error&) {
    ThrowFileError(path, "corrupt or not a checkpoint (cannot read it as a LibTorch archive)");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(value.toStringRef());
  } catch (const nlohmann::json::exception&) {
    ThrowFileError(path, "has a corrupt header");
  }
  if (j.value("format", "") != kCheckpointFormat) ThrowFileError(path, "is not a " + std::string(kCheckpointFormat) + " checkpoint");
  CheckpointHeader h;
  try {
    h.config = ConfigFromJson(j.at("config"));
    h.hands = j.at("hands").get<std::vector<std::string>>();
    h.keypoint_hashes = j.at("keypoint_hashes").get<std::map<std::string, std::string>>();
    h.dataset_id = j.at("dataset_id").get<std::string>();
    h.git_revision = j.at("git_revision").get<std::string>();
    h.epoch = j.at("epoch").get<int>();
    h.best_val_loss = j.at("best_val_loss").get<double>();
  } catch (const std::exception& e) {
    ThrowFileError(path, std::string("has a bad header: ") + e.what());
  }
  return h;
}

void LoadCheckpoint(const fs::path& path, GeoMatchNet& net, torch::optim::Adam* optimizer) {
  nlohmann::json saved = ToJson(ReadCheckpointHeader(path).config), wanted = ToJson(net->config());
  saved.erase("epochs");
  wanted.erase("epochs");
  if (saved != wanted) ThrowFileError(path, "is a model with other settings: " + saved.dump());
  try {
    torch::serialize::InputArchive archive, model;
    archive.load_from(path.string(), net->parameters().front().device());
    archive.read("model", model);
    net->load(model);
    if (optimizer) {
      torch::serialize::InputArchive opt;
      if (archive.try_read("optimizer", opt)) optimizer->load(opt);
    }
  } catch (const c10::Error&) {
    ThrowFileError(path, "weights do not fit this model (corrupt file or other sizes)");
  }
}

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
    if (fs::exists(history_file)) {
      for (const auto& e : ReadJsonFile(history_file)) {
        if (e.at("epoch").get<int>() > start_epoch) break;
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
    }
  }
  if (start_epoch == 0 && !options.init.empty()) LoadCheckpoint(options.init, net);  // same sizes, or a clear error
  net->train();
  const std::vector<torch::Tensor> params = net->parameters();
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
      optimizer.zero_grad();
      loss.total.backward();
      torch::nn::utils::clip_grad_value_(params, config.clip);
      optimizer.step();
      const double value = loss.total.item<double>();
      train_loss += value;
      if (options.on_batch) options.on_batch(epoch, b + 1, batches, value);
    }
    EpochMetrics m = options.val.empty() ? EpochMetrics{} : Evaluate(net, set, options.val, config.batch);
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
    nlohmann::json rows = nlohmann::json::array();
    for (const EpochMetrics& e : history) {
      rows.push_back({{"epoch", e.epoch}, {"train_loss", e.train_loss}, {"val_loss", e.val_loss},
                      {"precision", e.precision}, {"recall", e.recall}, {"top1_error_m", e.top1_error},
                      {"random_top1_error_m", e.random_top1_error}, {"rank", e.rank},
                      {"ar_top1_error_m", e.ar_top1_error}, {"ar_rank", e.ar_rank}, {"seconds", e.seconds}});
    }
    WriteJsonFileAtomically(history_file, rows);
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
    WriteTextAtomically(options.out / "log.csv", csv);
    SaveCheckpoint(last, net, &optimizer, header);
    if (options.on_epoch) options.on_epoch(m);
  }
  return history;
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
