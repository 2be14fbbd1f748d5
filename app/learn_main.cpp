// geomatch-learn: the commands that need the network (LibTorch), in their own executable so the
// other commands start without LibTorch's ~0.5 s and 160 MB. `geomatch train|predict ...` run
// this program.
//   train    --dataset ds/ --preset cpu|paper --out run/   (resumes run/last.pt)
//   predict  --model run/best.pt --hand H --object O [--topk 0,20,50,100] -o grasps.json
//   bench    training-step and inference timings at a preset
//   dataset import|export   MultiDex pickles (learn_dataset.cpp)
#include <malloc.h>
#include <time.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <tuple>
#include <torch/csrc/autograd/profiler_legacy.h>

#include "app/cli_util.h"
#include "app/learn_commands.h"
#include "app/progress.h"
#include "app/shake_report.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/common/rng.h"
#include "core/eval/grasp_eval.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/ik/contacts_io.h"
#include "core/ik/grasp_touch.h"
#include "core/ik/ik_solver.h"
#include "core/model/predict.h"
#include "render/plot.h"

namespace geomatch::app {
namespace {

namespace fs = std::filesystem;

void WriteLossCurve(const fs::path& path, const std::vector<EpochMetrics>& history) {
  render::PlotSeries train{"train loss", {}, {}, Eigen::Vector4f(0.15f, 0.4f, 0.85f, 1)};
  render::PlotSeries val{"validation loss", {}, {}, Eigen::Vector4f(0.9f, 0.4f, 0.1f, 1)};
  for (const EpochMetrics& m : history) {
    train.x.push_back(m.epoch);
    train.y.push_back(m.train_loss);
    val.x.push_back(m.epoch);
    val.y.push_back(m.val_loss > 0 ? m.val_loss : NAN);
  }
  render::WritePng(path, render::LinePlot({train, val}, "GeoMatch training loss", "epoch"));
}

struct TrainArgs {
  std::string dataset, preset = "cpu", out, hands, val_objects, init;
  int epochs = 0, batch = 0, per_object = 0;
  std::optional<uint64_t> seed;
};

void RunTrain(const TrainArgs& a, const DataRoot& root) {
  ModelConfig config = PresetConfig(a.preset);
  if (a.epochs > 0) config.epochs = a.epochs;
  if (a.batch > 0) config.batch = a.batch;
  if (a.seed) config.seed = *a.seed;
  const GraspDataset dataset = GraspDataset::Open(a.dataset);
  std::cerr << "train: loading " << a.dataset << " (labels, graphs)\n";
  const TrainingSet set(dataset, root, config, SplitList(a.hands));
  TrainOptions o;
  o.out = a.out;
  SplitByObject(set, SplitList(a.val_objects), &o.train, &o.val);
  if (a.per_object > 0) {  // as if only that much data existed: validation too
    LimitPerObject(set, a.per_object, &o.train);
    LimitPerObject(set, a.per_object, &o.val);
  }
  o.init = a.init;
  std::string hands;
  for (const NetHand& h : set.hands()) hands += (hands.empty() ? "" : ", ") + h.name;
  std::cerr << "train: contact labels of " << set.cached_label_hands() << " of " << set.hands().size()
            << " hand(s) from the cache in " << (fs::path(a.dataset) / "labels").string() << ", the rest computed\n";
  std::cerr << "train: " << o.train.size() << " training and " << o.val.size() << " validation grasps, hands " << hands
            << ", " << set.objects().size() << " objects; preset " << config.preset << ", " << config.epochs
            << " epochs of batch " << config.batch << "\n";
  const int batches = static_cast<int>((o.train.size() + config.batch - 1) / config.batch);
  Progress progress("train", config.epochs * batches, "batches");
  std::vector<EpochMetrics> history;
  o.on_batch = [&](int epoch, int b, int, double loss) {
    char detail[64];
    std::snprintf(detail, sizeof detail, "epoch %d, loss %.4f", epoch + 1, loss);
    progress.Update(epoch * batches + b, detail);
  };
  o.on_epoch = [&](const EpochMetrics& m) {
    history.push_back(m);
    std::fprintf(stderr,
                 "epoch %3d  train %.4f  val %.4f  precision %.3f  recall %.3f  top-1 %.1f mm (random %.1f mm)  "
                 "rank %.3f  AR top-1 %.1f mm, rank %.3f  %.1f s\n",
                 m.epoch, m.train_loss, m.val_loss, m.precision, m.recall, 1000 * m.top1_error,
                 1000 * m.random_top1_error, m.rank, 1000 * m.ar_top1_error, m.ar_rank, m.seconds);
  };
  const auto all = Train(config, set, o);
  WriteLossCurve(fs::path(a.out) / "loss.png", all);
  std::cout << "trained " << all.size() << " epochs -> " << (fs::path(a.out) / "best.pt").string() << " (log.csv, loss.png)\n";
}

struct EvaluateArgs {
  std::string model, dataset, hands, val_objects, split = "val";
};

// A reference for the P_F rank that needs no network: each grasp's true contact ranked under
// a map made from the other grasps of the same hand and object (a 1 cm Gaussian at each of
// their contacts of that keypoint). No map of the object and hand alone can rank the contacts
// of grasps it cannot see much better than their neighbours do. Sums of ranks and their count,
// so that rows of several hands add up.
struct RankSum {
  double sum = 0;
  int count = 0;
};
RankSum DensityRank(const TrainingSet& set, const std::vector<int>& indices) {
  std::map<std::pair<int, int>, std::vector<int>> groups;
  for (int i : indices) groups[{set.samples()[i].hand, set.samples()[i].object}].push_back(i);
  constexpr double kSigma = 0.01;
  RankSum out;
  for (const auto& [key, members] : groups) {
    const Points& p = set.objects()[key.second].points;
    const Eigen::Index n = p.rows();
    for (int k = 0; k < kNumKeypoints; ++k) {
      // Each member's Gaussian over the object once (empty when keypoint k is not in contact).
      std::vector<Eigen::VectorXd> bump(members.size());
      for (size_t m = 0; m < members.size(); ++m) {
        const ContactLabels& l = set.samples()[members[m]].labels;
        if (!l.in_contact[k]) continue;
        const Eigen::RowVector3d c = p.row(l.nearest[k]);
        bump[m] = (-(p.rowwise() - c).rowwise().squaredNorm() / (2 * kSigma * kSigma)).array().exp().matrix();
      }
      for (size_t m = 0; m < members.size(); ++m) {
        if (bump[m].size() == 0) continue;
        Eigen::VectorXd score = Eigen::VectorXd::Zero(n);
        for (size_t o = 0; o < members.size(); ++o) {
          if (o != m && bump[o].size() > 0) score += bump[o];
        }
        const double truth = score[set.samples()[members[m]].labels.nearest[k]];
        out.sum += RankFraction((score.array() > truth).count(), n);
        ++out.count;
      }
    }
  }
  return out;
}

// The validation metrics of a checkpoint, per hand, on a data set's split (the same split as
// `train` makes with the same --val-objects).
void RunEvaluate(const EvaluateArgs& a, const DataRoot& root) {
  const CheckpointHeader header = ReadCheckpointHeader(a.model);
  GeoMatchNet net(header.config);
  LoadCheckpoint(a.model, net);
  const GraspDataset dataset = GraspDataset::Open(a.dataset);
  std::vector<std::string> hands = SplitList(a.hands);
  if (hands.empty()) {  // the model's hands that the data set has
    for (const std::string& h : header.hands) {
      if (dataset.manifest().hands.count(h)) hands.push_back(h);
    }
    if (hands.empty()) throw Error("data set " + a.dataset + " has none of the model's hands");
  }
  for (const std::string& h : hands) {
    if (std::find(header.hands.begin(), header.hands.end(), h) == header.hands.end()) {
      ThrowFileError(a.model, "was not trained on hand '" + h + "'");
    }
    // The labels come from the data set's keypoints: they must be the ones the model learnt.
    const auto in_data = dataset.manifest().hands.find(h);
    if (in_data != dataset.manifest().hands.end() && in_data->second.keypoints_hash != header.keypoint_hashes.at(h)) {
      ThrowFileError(a.model, "was trained with other keypoints of '" + h + "' than data set " + a.dataset + " has");
    }
  }
  const TrainingSet set(dataset, root, header.config, hands);
  std::vector<int> train, val;
  SplitByObject(set, SplitList(a.val_objects), &train, &val);
  std::vector<int> chosen = a.split == "train" ? train : val;
  if (a.split == "all") chosen.insert(chosen.end(), train.begin(), train.end());
  if (chosen.empty()) throw Error("data set " + a.dataset + " has no " + a.split + " grasps for these hands");
  std::set<std::string> objects;
  for (int i : chosen) objects.insert(set.objects()[set.samples()[i].object].name);
  std::string names;
  for (const std::string& o : objects) names += (names.empty() ? "" : ", ") + o;
  std::printf("%s on %s, %s split (%zu grasps; objects %s)\n", a.model.c_str(), a.dataset.c_str(), a.split.c_str(),
              chosen.size(), names.c_str());
  std::printf("rank: the true contact vertex's rank among the object's points, 0 best, 0.5 chance; data rank: its\n"
              "rank under the other grasps' contacts on the same object (a reference no P_F can beat by much)\n\n");
  std::printf("| hand | grasps | loss | P_F top-1 mm | random mm | P_F rank | data rank | AR top-1 mm | AR rank |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  auto row = [&](const std::string& name, const std::vector<int>& indices, const RankSum& density) {
    const EpochMetrics m = Evaluate(net, set, indices, header.config.batch);
    std::printf("| %s | %zu | %.4f | %.1f | %.1f | %.3f | %.3f | %.1f | %.3f |\n", name.c_str(), indices.size(),
                m.val_loss, 1000 * m.top1_error, 1000 * m.random_top1_error, m.rank,
                density.count ? density.sum / density.count : 0, 1000 * m.ar_top1_error, m.ar_rank);
  };
  RankSum density_all;  // the data's map is per hand and object: the hands' sums add up
  for (size_t h = 0; h < set.hands().size(); ++h) {
    std::vector<int> of_hand;
    for (int i : chosen) {
      if (set.samples()[i].hand == static_cast<int>(h)) of_hand.push_back(i);
    }
    if (of_hand.empty()) continue;
    const RankSum density = DensityRank(set, of_hand);
    density_all.sum += density.sum;
    density_all.count += density.count;
    row(set.hands()[h].name, of_hand, density);
  }
  if (set.hands().size() > 1) row("all", chosen, density_all);
}

struct PredictArgs {
  std::string model, hand, object, out, topk = "0,20,50,100", maps, keypoints, approach_choice = "touch";
  double noise = 0, reach_slack = 0.01, unflagged_weight = kNoContactWeight;
  bool partial = false, eval = false, unseen_hand = false, reach = false, no_palm_starts = false;
  int candidates = 1, sample_top = 0;
  uint64_t seed = 0;
};

// The object's cloud as the network sees it at inference: 2048 seeded surface samples, then
// the paper's robustness edits (noise, table-top cut), then the first N points.
PointCloud InferenceCloud(const TriMesh& mesh, const PredictArgs& a, int points) {
  PointCloud cloud = SampleSurface(mesh, 2048, a.seed).cloud;
  if (a.noise > 0) {
    Rng rng(a.seed + 1);
    for (int i = 0; i < cloud.Size(); ++i) {
      for (int k = 0; k < 3; ++k) cloud.points(i, k) += a.noise * std::clamp(rng.Normal(), -1.0, 1.0);
    }
  }
  if (a.partial) {
    const double zmin = cloud.points.col(2).minCoeff(), zmax = cloud.points.col(2).maxCoeff();
    const double cut = zmin + (zmax - zmin) / 6;
    std::vector<int> keep;
    for (int i = 0; i < cloud.Size(); ++i) {
      if (cloud.points(i, 2) >= cut) keep.push_back(i);
    }
    PointCloud kept;
    kept.points.resize(static_cast<Eigen::Index>(keep.size()), 3);
    kept.normals.resize(static_cast<Eigen::Index>(keep.size()), 3);
    for (size_t j = 0; j < keep.size(); ++j) {
      kept.points.row(j) = cloud.points.row(keep[j]);
      kept.normals.row(j) = cloud.normals.row(keep[j]);
    }
    // Refill to the size the model needs by repeating the kept points in order.
    while (kept.Size() < points) {
      const int extra = std::min(points - kept.Size(), static_cast<int>(keep.size()));
      PointCloud grown;
      grown.points.resize(kept.Size() + extra, 3);
      grown.normals.resize(kept.Size() + extra, 3);
      grown.points << kept.points, kept.points.topRows(extra);
      grown.normals << kept.normals, kept.normals.topRows(extra);
      kept = grown;
    }
    cloud = kept;
  }
  return cloud;
}

void RunPredict(const PredictArgs& a, const DataRoot& root) {
  std::vector<int> ranks;
  for (const std::string& r : SplitList(a.topk)) {
    try {
      ranks.push_back(std::stoi(r));
    } catch (const std::exception&) {
      throw Error("bad --topk '" + a.topk + "' (want ranks like 0,20,50,100)");
    }
  }
  if (ranks.empty()) throw Error("--topk needs at least one rank");
  const CheckpointHeader header = ReadCheckpointHeader(a.model);
  const HandModel hand = LoadHand(a.hand, root);
  const bool known_hand = std::find(header.hands.begin(), header.hands.end(), hand.name()) != header.hands.end();
  if (!known_hand && !a.unseen_hand) {
    std::string known;
    for (const auto& h : header.hands) known += (known.empty() ? "" : ", ") + h;
    ThrowFileError(a.model, "was not trained on hand '" + hand.name() + "' (it knows: " + known +
                                "; --unseen-hand predicts for it anyway)");
  }
  const auto keypoint_file = a.keypoints.empty() ? DefaultKeypointFile(hand) : std::optional<fs::path>(a.keypoints);
  if (!keypoint_file) throw Error("hand '" + hand.name() + "' has no keypoint file");
  const KeypointSet keypoints = LoadKeypoints(*keypoint_file, hand);
  const std::string hash = HashText(ReadJsonFile(*keypoint_file).dump());
  if (!known_hand) {
    std::cerr << "predict: " << a.model << " never saw " << hand.name() << "; predicting zero-shot\n";
  } else if (header.keypoint_hashes.at(hand.name()) != hash) {
    ThrowFileError(a.model, "was trained with other keypoints of '" + hand.name() + "' than " + keypoint_file->string() +
                                " (hash " + header.keypoint_hashes.at(hand.name()) + " vs " + hash + ")");
  }
  const TriMesh mesh = LoadMesh(ResolveObject(a.object, root));
  const auto t0 = std::chrono::steady_clock::now();
  GeoMatchNet net(header.config);
  LoadCheckpoint(a.model, net);
  net->to(TrainingDevice());
  const NetHand net_hand = MakeNetHand(hand, keypoints, hash, header.config);
  const NetObject net_object = MakeNetObject(a.object, InferenceCloud(mesh, a, header.config.object_points), header.config);
  PredictOptions options;
  const std::optional<KeypointReach> reach =
      a.reach ? std::optional<KeypointReach>(ComputeKeypointReach(hand, keypoints)) : std::nullopt;
  if (reach) options.reach = &*reach;
  options.reach_slack = a.reach_slack;
  options.candidates = a.candidates;
  options.sample_top = a.sample_top;
  options.seed = a.seed;
  const Prediction p = PredictContacts(net, net_hand, net_object, ranks, options);

  // IK for every chain (PROTOCOL: targets 5 mm out along the normals; unflagged contacts weigh
  // less); with several chains per rank, the grasp is the pose that touches the object best.
  const SurfaceDistance surface(mesh);
  const Eigen::Vector3d object_centre = Bounds(mesh).center();
  IkOptions ik_options;
  ik_options.penetration = true;
  ik_options.palm_starts = !a.no_palm_starts;
  const IkSolver solver(hand, keypoints, ik_options);
  const bool by_touch = a.approach_choice == "touch";
  const TouchMeter touch_meter(hand, surface);
  nlohmann::json grasps = nlohmann::json::array();
  std::vector<GraspSpec> specs;
  std::vector<const PredictedGrasp*> picked;
  double ik_seconds = 0;
  for (size_t first = 0; first < p.grasps.size(); first += static_cast<size_t>(a.candidates)) {
    // Every chain's pose (with --approach-choice touch, one per IK approach) competes by touch.
    std::vector<IkResult> solved;
    std::vector<Eigen::VectorXd> poses;
    std::vector<size_t> chain_of;
    for (size_t c = first; c < first + static_cast<size_t>(a.candidates); ++c) {
      const PredictedGrasp& g = p.grasps[c];
      IkProblem problem = ContactProblem(g.contacts, g.normals);
      for (int i = 0; i < kNumKeypoints; ++i) problem.weights[i] = g.flag[i] ? 1.0 : a.unflagged_weight;
      problem.object_centre = object_centre;
      problem.object_surface = &surface;
      const std::vector<IkResult> results =
          by_touch ? solver.SolveEachApproach(problem) : std::vector<IkResult>{solver.Solve(problem)};
      for (const IkResult& r : results) {
        solved.push_back(r);
        ik_seconds += r.seconds;
        poses.push_back(r.q);
        chain_of.push_back(c);
      }
    }
    GraspTouch best_touch;
    const size_t chosen = touch_meter.Best(poses, &best_touch);
    const PredictedGrasp& g = p.grasps[chain_of[chosen]];
    const IkResult& r = solved[chosen];
    picked.push_back(&g);
    nlohmann::json contacts = nlohmann::json::array(), normals = nlohmann::json::array();
    for (int i = 0; i < kNumKeypoints; ++i) {
      contacts.push_back({g.contacts(i, 0), g.contacts(i, 1), g.contacts(i, 2)});
      normals.push_back({g.normals(i, 0), g.normals(i, 1), g.normals(i, 2)});
    }
    grasps.push_back({{"hand", hand.name()},
                      {"object", a.object},
                      {"rank", g.rank},
                      {"candidate", g.candidate},
                      {"touch", {{"points", best_touch.points},
                                 {"directions", best_touch.directions},
                                 {"surround", best_touch.surround},
                                 {"max_penetration_m", best_touch.max_penetration}}},
                      {"q", std::vector<double>(r.q.data(), r.q.data() + r.q.size())},
                      {"contacts", contacts},
                      {"normals", normals},
                      {"flags", g.flag},
                      {"likelihoods", g.probability},
                      {"vertices", g.vertex},
                      {"reach_fallbacks", g.reach_fallbacks},
                      {"ik_max_error_m", r.max_error},
                      {"ik_approach", r.palm_approach ? "palm" : "centroid"}});
    specs.push_back({hand.name(), a.object, r.q});
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteJsonFileAtomically(a.out, {{"model", a.model}, {"grasps", grasps}});
  std::cout << "predicted " << grasps.size() << " grasps for " << hand.name() << " on " << a.object << ": network "
            << std::lround(1000 * p.seconds) << " ms, IK " << std::lround(1000 * ik_seconds) << " ms, total "
            << std::lround(1000 * total) << " ms -> " << a.out << "\n";
  if (!a.maps.empty()) {
    // The inspector's view of the prediction: the cloud, P_F per keypoint, each grasp's AR marginals.
    nlohmann::json maps = {{"hand", hand.name()}, {"object", a.object}};
    maps["points"] = nlohmann::json::array();
    for (int v = 0; v < net_object.points.rows(); ++v) {
      maps["points"].push_back({net_object.points(v, 0), net_object.points(v, 1), net_object.points(v, 2)});
    }
    maps["likelihood"] = nlohmann::json::array();
    for (int i = 0; i < kNumKeypoints; ++i) {
      const Eigen::VectorXf col = p.likelihood.col(i);
      maps["likelihood"].push_back(std::vector<float>(col.data(), col.data() + col.size()));
    }
    maps["grasps"] = nlohmann::json::array();
    for (size_t g = 0; g < picked.size(); ++g) {
      nlohmann::json marginals = nlohmann::json::array();
      for (const auto& m : picked[g]->marginals) marginals.push_back(std::vector<float>(m.data(), m.data() + m.size()));
      maps["grasps"].push_back({{"rank", picked[g]->rank}, {"vertices", picked[g]->vertex}, {"marginals", marginals},
                                {"q", grasps[g]["q"]}});
    }
    WriteJsonFileAtomically(a.maps, maps, -1);
    std::cout << "likelihood maps -> " << a.maps << "\n";
  }
  if (a.eval) {
    std::vector<Eigen::VectorXd> poses;
    std::vector<std::string> labels;
    for (size_t g = 0; g < specs.size(); ++g) {
      poses.push_back(specs[g].q);
      labels.push_back("rank " + std::to_string(picked[g]->rank));
    }
    ShakeAndReport(hand, mesh, a.object, poses, labels, std::cout);
  }
}

struct BenchArgs {
  std::string preset = "paper";
  int batch = 8, steps = 5;
  bool profile = false;
};

// Runs `body` under LibTorch's profiler and prints the operators that took the most time of
// their own (excluding the operators they called), summed over every thread; matrix products
// are told apart by their operand shapes.
template <class F>
void PrintProfile(const char* title, F body) {
  namespace prof = torch::autograd::profiler;
  prof::enableProfilerLegacy(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU, true));
  const auto t0 = std::chrono::steady_clock::now();
  body();
  const double wall = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  const prof::thread_event_lists lists = prof::disableProfilerLegacy();
  std::map<std::string, std::pair<double, int>> self;  // name -> (microseconds, calls)
  for (const auto& list : lists) {
    struct Open {
      const prof::LegacyEvent* start;
      double children;
    };
    std::vector<Open> stack;
    for (const prof::LegacyEvent& e : list) {
      if (e.kind() == prof::EventKind::PushRange) {
        stack.push_back({&e, 0});
      } else if (e.kind() == prof::EventKind::PopRange && !stack.empty()) {
        const Open o = stack.back();
        stack.pop_back();
        const double us = o.start->cpuElapsedUs(e);
        std::string key = o.start->name();
        if (key == "aten::mm" || key == "aten::addmm" || key == "aten::bmm") {
          for (const auto& shape : o.start->shapes()) {
            if (shape.empty()) continue;
            key += " [";
            for (size_t d = 0; d < shape.size(); ++d) key += (d ? "," : "") + std::to_string(shape[d]);
            key += "]";
          }
        }
        auto& entry = self[key];
        entry.first += us - o.children;
        entry.second += 1;
        if (!stack.empty()) stack.back().children += us;
      }
    }
  }
  std::vector<std::tuple<double, std::string, int>> order;  // own time, name, calls
  double total = 0;
  for (const auto& [name, v] : self) {
    order.emplace_back(v.first, name, v.second);
    total += v.first;
  }
  std::sort(order.rbegin(), order.rend());
  std::printf("%s: %.1f ms wall, %.1f ms in operators over all threads; top operators by own time:\n", title, wall / 1000,
              total / 1000);
  for (size_t i = 0; i < std::min<size_t>(order.size(), 16); ++i) {
    const auto& [us, name, calls] = order[i];
    std::printf("  %8.1f ms %5.1f%%  %6d calls  %s\n", us / 1000, 100 * us / total, calls, name.c_str());
  }
}

// Timings at a preset on synthetic clouds (sphere and box samples): a training step
// (forward + backward + Adam) per sample, and inference for 4 grasps (network only).
void RunBench(const BenchArgs& a) {
  ModelConfig c = PresetConfig(a.preset);
  c.batch = a.batch;
  torch::manual_seed(0);
  GeoMatchNet net(c);
  const torch::Device device = TrainingDevice();
  net->to(device);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(c.lr).betas({c.beta1, c.beta2}));
  Rng rng(1);
  auto cloud = [&](int n) {
    PointCloud pc;
    pc.points.resize(n, 3);
    pc.normals = Points::Zero(n, 3);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d p(rng.Normal(), rng.Normal(), rng.Normal());
      pc.points.row(i) = 0.05 * p.normalized().transpose();
    }
    return pc;
  };
  const NetObject object = MakeNetObject("sphere", cloud(c.object_points), c);
  ModelConfig hand_config = c;
  hand_config.object_points = c.hand_points;
  const NetObject hand_graph = MakeNetObject("hand", cloud(c.hand_points), hand_config);
  NetHand hand;
  hand.x = hand_graph.x;
  hand.row_ptr = hand_graph.row_ptr;
  hand.cols = hand_graph.cols;
  hand.values = hand_graph.values;
  for (int i = 0; i < kNumKeypoints; ++i) hand.keypoint_vertex[i] = i * 10;
  // A batch of identical samples with a plausible label pattern.
  GraphBatch batch;
  const int64_t b = a.batch, n = c.object_points, m = c.hand_points;
  batch.object_x = object.x.unsqueeze(0).expand({b, n, 3}).contiguous();
  batch.hand_x = hand.x.unsqueeze(0).expand({b, m, 3}).contiguous();
  batch.object_adj = BlockDiagonal(std::vector<const NetObject*>(b, &object), n);
  batch.hand_adj = BlockDiagonal(std::vector<const NetHand*>(b, &hand), m);
  batch.keypoints = torch::tensor(std::vector<int64_t>(hand.keypoint_vertex.begin(), hand.keypoint_vertex.end()))
                        .unsqueeze(0).expand({b, kNumKeypoints}).contiguous();
  batch.contacts = torch::arange(kNumKeypoints, torch::kLong).mul(7).unsqueeze(0).expand({b, kNumKeypoints}).contiguous();
  batch.labels = torch::zeros({b, n, kNumKeypoints});
  batch.labels.narrow(1, 0, 20).fill_(1);
  batch = batch.To(device);
  const std::vector<torch::Tensor> params = net->parameters();
  std::vector<double> times;
  auto train_step = [&] {
    const LossTerms loss = GeoMatchLoss(net->Forward(batch), batch, c);
    optimizer.zero_grad();
    loss.total.backward();
    torch::nn::utils::clip_grad_value_(params, c.clip);
    optimizer.step();
  };
  for (int s = 0; s < a.steps + 1; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    train_step();
    if (s > 0) times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (a.profile) PrintProfile("training step", train_step);
  std::sort(times.begin(), times.end());
  const double step = times[times.size() / 2];
  // Dense multiply-adds of one sample's forward pass; backward is about twice that.
  const double h = c.hidden, e = c.embedding, p = c.projection, r = c.ar_hidden;
  double macs = (n + m) * (3 * h + 3 * h * h + h * e) + n * e * p + kNumKeypoints * e * p + n * kNumKeypoints * e;
  // Each AR module's first layer runs as a per-vertex [P + 3] -> R product (GeoMatchNetImpl::ArLogits).
  for (int k = 1; k < kNumKeypoints; ++k) macs += n * ((p + 3) * r + 2 * r * r + r);
  const double flops = 3 * 2 * macs * b;
  // The machine's matrix-multiply peak, measured here on the encoder's widest shape.
  const torch::Tensor x = torch::randn({8192, static_cast<int64_t>(h)}), w = torch::randn({static_cast<int64_t>(h), static_cast<int64_t>(h)});
  std::vector<double> mm;
  torch::Tensor y = torch::empty({8192, static_cast<int64_t>(h)});  // preallocated: times the product, not page faults
  for (int s = 0; s < 6; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    torch::mm_out(y, x, w.t());
    if (s > 0) mm.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(mm.begin(), mm.end());
  const double peak = 2.0 * 8192 * h * h / mm[mm.size() / 2];
  std::printf("training step on %s, preset %s, batch %d, %d threads: median %.3f s per step, %.3f s per sample; "
              "%.1f GFLOP/s = %.0f%% of the measured matmul peak (%.1f GFLOP/s)\n",
              device.str().c_str(), c.preset.c_str(), a.batch, torch::get_num_threads(), step, step / a.batch, flops / step / 1e9,
              100 * flops / step / peak, peak / 1e9);
  // Inference: encode once, 4 grasps (network only; IK is timed by predict).
  NetObject single = object;
  std::vector<double> infer;
  for (int s = 0; s < a.steps + 1; ++s) {
    const Prediction pr = PredictContacts(net, hand, single, {0, 20, 50, 100});
    if (s > 0) infer.push_back(pr.seconds);
  }
  if (a.profile) PrintProfile("inference", [&] { PredictContacts(net, hand, single, {0, 20, 50, 100}); });
  std::sort(infer.begin(), infer.end());
  std::printf("inference, preset %s: median %.1f ms for 4 grasps (encoder + 5 AR steps each)\n", c.preset.c_str(),
              1000 * infer[infer.size() / 2]);
}

}  // namespace
}  // namespace geomatch::app

int main(int argc, char** argv) {
  using namespace geomatch::app;
  // libgomp has read its settings by now; with new ones, start again (once: the variable is set).
  if (SetLearnEnvironment()) ::execv("/proc/self/exe", argv);
  // glibc serves blocks over 32 MiB (and smaller ones at first) with fresh mmap pages and unmaps
  // them on free, so every large tensor paid a page fault per 4 KiB: the paper preset's
  // [16384, 512] products ran at 35 GFLOP/s instead of 160. Keep freed memory for reuse instead.
  ::mallopt(M_MMAP_MAX, 0);
  ::mallopt(M_TRIM_THRESHOLD, 1 << 30);
  ::mallopt(M_TOP_PAD, 256 << 20);
  CLI::App app{"GeoMatch Studio: train the GeoMatch network and predict grasps (LibTorch)", "geomatch-learn"};
  app.require_subcommand(1);
  static TrainArgs t;
  auto* train = app.add_subcommand("train", "train on a grasp data set (resumes --out/last.pt)");
  std::string* train_data = AddDataOption(train);
  train->add_option("--dataset", t.dataset, "data set from geomatch synth")->required();
  train->add_option("--preset", t.preset, "paper | cpu")->capture_default_str();
  train->add_option("--hands", t.hands, "train on these hands only (a,b,c)");
  train->add_option("--val-objects", t.val_objects, "validation objects (a,b); default every fifth object");
  train->add_option("--epochs", t.epochs, "epochs (default: the preset's)");
  train->add_option("--batch", t.batch, "batch size (default: the preset's)");
  train->add_option("--seed", t.seed, "seed of the weights, shuffles and augmentation (default: the preset's, 42)");
  train->add_option("--per-object", t.per_object, "use the first N grasps of each hand and object only (training and validation)");
  train->add_option("--init", t.init, "start from this checkpoint's weights (fine-tuning; same preset)")
      ->check(CLI::ExistingFile);
  train->add_option("-o,--out", t.out, "run folder: last.pt, best.pt, log.csv, loss.png")->required();
  train->callback([train_data] { RunTrain(t, ResolveDataRoot(*train_data)); });

  static EvaluateArgs ev;
  auto* evaluate = app.add_subcommand("evaluate", "a checkpoint's contact-map metrics per hand on a data set split");
  std::string* evaluate_data = AddDataOption(evaluate);
  evaluate->add_option("--model", ev.model, "checkpoint (best.pt)")->required()->check(CLI::ExistingFile);
  evaluate->add_option("--dataset", ev.dataset, "data set from geomatch synth")->required();
  evaluate->add_option("--hands", ev.hands, "these hands only (a,b); default the model's hands in the data set");
  evaluate->add_option("--val-objects", ev.val_objects, "validation objects as given to train (default every fifth)");
  evaluate->add_option("--split", ev.split, "val | train | all")->capture_default_str()->check(CLI::IsMember({"val", "train", "all"}));
  evaluate->callback([evaluate_data] { RunEvaluate(ev, ResolveDataRoot(*evaluate_data)); });

  static PredictArgs p;
  auto* predict = app.add_subcommand("predict", "contacts, IK poses (and shake tests) for a hand on an object");
  std::string* predict_data = AddDataOption(predict);
  predict->add_option("--model", p.model, "checkpoint (best.pt)")->required();
  predict->add_option("--hand", p.hand, "hand")->required();
  predict->add_option("--object", p.object, "object name or mesh")->required();
  predict->add_option("--topk", p.topk, "ranks of keypoint 0's vertex, one grasp each")->capture_default_str();
  predict->add_option("--keypoints", p.keypoints, "keypoint JSON (default: the hand's own)");
  predict->add_option("--noise", p.noise, "Gaussian noise on the cloud (m, clipped at 1 sigma)");
  predict->add_flag("--partial", p.partial, "table-top cut: drop the lowest sixth of the cloud");
  predict->add_option("--seed", p.seed, "seed of the cloud sampling and of --candidates' sampled chains")
      ->capture_default_str();
  predict->add_flag("--eval", p.eval, "run the shake test on every grasp");
  predict->add_flag("--reach", p.reach,
                    "each AR step's arg-max only over vertices within the hand's keypoint reach of the earlier contacts");
  predict->add_option("--reach-slack", p.reach_slack, "give on the --reach test (m)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  predict->add_option("--unflagged-weight", p.unflagged_weight,
                      "IK weight of keypoints whose contact probability is below 0.5 (flagged ones weigh 1)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  predict->add_flag("--no-palm-starts", p.no_palm_starts,
                    "IK starts only from the contacts' centroid approach (as before the palm-contact starts)");
  predict->add_option("--approach-choice", p.approach_choice,
                      "which IK approach's pose a chain keeps: cost (the lowest final cost of all starts) or "
                      "touch (each approach's best start competes by touch, as --candidates' chains do)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cost", "touch"}));
  predict->add_option("--candidates", p.candidates,
                      "contact chains per rank: the arg-max one and C-1 drawn from each AR step's likeliest "
                      "vertices (--sample-top); the grasp is the IK pose that touches the object best (see README)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  predict->add_option("--sample-top", p.sample_top,
                      "--candidates' sampled chains draw each AR step in proportion to the vertices' probability, "
                      "among this many most likely ones (0: among all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  predict->add_flag("--unseen-hand", p.unseen_hand, "allow a hand the model was not trained on (zero-shot)");
  predict->add_option("--maps", p.maps, "also write the likelihood maps (JSON) for the inspector");
  predict->add_option("-o,--out", p.out, "grasps JSON (geomatch eval --grasps reads it)")->required();
  predict->callback([predict_data] { RunPredict(p, ResolveDataRoot(*predict_data)); });

  static BenchArgs b;
  auto* bench = app.add_subcommand("bench", "time a training step and inference at a preset");
  bench->add_option("--preset", b.preset, "paper | cpu")->capture_default_str();
  bench->add_option("--batch", b.batch, "batch size")->capture_default_str();
  bench->add_option("--steps", b.steps, "timed steps (median reported)")->capture_default_str();
  bench->add_flag("--profile", b.profile, "also print the operators that take the time (LibTorch profiler)");
  bench->callback([] { RunBench(b); });
  AddMultiDexCommands(app);
  // Debian's LibTorch starts with one intra-op thread on this machine; use every core unless
  // told otherwise (measured: the paper-preset training step runs on 1 thread by default).
  if (!std::getenv("OMP_NUM_THREADS")) torch::set_num_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return geomatch::app::ReportParseError(app, e, "geomatch-learn");
  } catch (const geomatch::Error& e) {
    std::cerr << "geomatch-learn: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "geomatch-learn: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
