// `geomatch predict`'s work for 4 grasps, end to end, per hand: the network (encode object and hand,
// keypoint 0's 4 ranks, 5 AR steps each), the object's distance set-up, IK of every contact chain
// and the touch choice among the poses, as app/learn/cmd_predict.cpp runs them (penetration term on
// the object's distance grid, both IK approaches, touch choice; a fresh grid per run, as one
// predict process has).
// Run: OMP_NUM_THREADS=1 GEOMATCH_DATA=../shared/data/gendexgrasp build/bench/bench_predict
// One thread, as eval's and synth's -j workers run: with LibTorch's two threads the network took
// 70-110 ms here instead of 4-25 ms, each run coming after the previous run's IK (measured
// 2026-12-20; a predict process runs its network first, when it is not affected).
//
// Predict/<hand>/chains:C/j:J   C contact chains per grasp (1: the paper's arg-max chain; 8: predict
//                           --candidates 8), the pose step on J threads (predict -j). Time: the 4
//                           grasps. Counters, medians over the run's iterations, in ms: net_ms,
//                           setup_ms (SurfaceDistance, SdfGrid, TouchMeter), pose_ms (IK and the touch
//                           choice, wall), ik_ms (IK summed over the threads); grid_nodes: the grid
//                           nodes computed (a tree search each).
// The network is the cpu preset, seeded, untrained, unless GEOMATCH_BENCH_MODEL names a checkpoint
// (then its config, and only the hands it was trained for make sense): the network's time does
// not depend on its weights, but IK's depends on the contacts, which are arbitrary for an
// untrained network (like random contacts on the object's cloud).
// Objects: ycb+mustard_bottle with GEOMATCH_DATA, else the bundled cylinder; hands: every hand
// with a keypoint file (the data set's five with GEOMATCH_DATA, and the bundled ones).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

#include "core/common/data_paths.h"
#include "core/data/catalog.h"
#include "core/formats/contacts_file.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/inference_cloud.h"
#include "core/geometry/surface_sampler.h"
#include "core/model/checkpoint.h"
#include "core/model/geomatch_net.h"
#include "core/model/model_config.h"
#include "core/model/predict.h"

namespace geomatch {
namespace {

struct PredictCase {
  std::shared_ptr<HandModel> hand;
  std::shared_ptr<KeypointSet> keypoints;
  std::shared_ptr<TriMesh> mesh;
  std::string object;
  int chains = 1;
  int threads = 1;  // of the pose step (predict -j)
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

GeoMatchNet MakeNet(ModelConfig* config) {
  torch::manual_seed(0);
  const char* model = std::getenv("GEOMATCH_BENCH_MODEL");
  if (!model) {
    *config = PresetConfig("cpu");
    return GeoMatchNet(*config);
  }
  *config = ReadCheckpointHeader(model).config;
  GeoMatchNet net(*config);
  LoadCheckpoint(model, net);
  return net;
}

void BM_Predict(benchmark::State& state, PredictCase c) {
  torch::NoGradGuard no_grad;
  ModelConfig config;
  GeoMatchNet net = MakeNet(&config);
  net->eval();
  const NetHand net_hand = MakeNetHand(*c.hand, *c.keypoints, "bench", config);
  const NetObject net_object = MakeNetObject(c.object, InferenceCloud(*c.mesh, {}, config.object_points), config);
  PredictOptions options;
  options.candidates = c.chains;
  IkOptions ik_options;
  ik_options.penetration = true;
  const IkSolver solver(*c.hand, *c.keypoints, ik_options);
  std::vector<double> net_s, setup_s, ik_s, pose_s, nodes;
  for (auto _ : state) {
    const Prediction p = PredictContacts(net, net_hand, net_object, {0, 1, 2, 3}, options);
    auto t = std::chrono::steady_clock::now();
    const PoseStepScene scene(*c.mesh);
    const TouchMeter touch(*c.hand, scene.surface);
    setup_s.push_back(Seconds(t));
    t = std::chrono::steady_clock::now();
    double ik = 0;  // summed over the threads
    for (const ChosenPose& pose : SolveAndChooseEach(solver, &touch, PoseStepChains(p, c.chains, kNoContactWeight),
                                                     scene.Object(), true, c.threads)) {
      ik += pose.ik_seconds;
    }
    const double pose_step = Seconds(t);
    nodes.push_back(static_cast<double>(scene.grid.computed_nodes()));
    net_s.push_back(p.seconds);
    ik_s.push_back(ik);
    pose_s.push_back(pose_step);
  }
  state.counters["net_ms"] = 1000 * Median(net_s);
  state.counters["setup_ms"] = 1000 * Median(setup_s);
  state.counters["ik_ms"] = 1000 * Median(ik_s);
  state.counters["pose_ms"] = 1000 * Median(pose_s);
  state.counters["grid_nodes"] = Median(nodes);
}

}  // namespace

void RegisterBenchmarks() {
  // As geomatch-learn does (app/learn/main.cpp): every core, unless OMP_NUM_THREADS says otherwise.
  if (!std::getenv("OMP_NUM_THREADS")) torch::set_num_threads(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const DataRoot data = DataDir("");
  const std::string object = data ? "ycb+mustard_bottle" : "cylinder";
  const auto mesh = std::make_shared<TriMesh>(LoadMesh(ResolveObject(object, data)));
  for (const std::string& name : KnownHands(data)) {
    const auto hand = std::make_shared<HandModel>(LoadHand(name, data));
    const auto file = DefaultKeypointFile(*hand);
    if (!file) continue;
    const auto keypoints = std::make_shared<KeypointSet>(LoadKeypoints(*file, *hand));
    if (!keypoints->palm_center) continue;
    for (const auto& [chains, threads] : {std::pair{1, 1}, {1, 2}, {8, 2}}) {
      const std::string label = "Predict/" + name + "/chains:" + std::to_string(chains) + "/j:" + std::to_string(threads);
      benchmark::RegisterBenchmark(label.c_str(), BM_Predict, PredictCase{hand, keypoints, mesh, object, chains, threads})
          ->Unit(benchmark::kMillisecond)
          ->MeasureProcessCPUTime()
          ->UseRealTime();
    }
  }
}

}  // namespace geomatch
