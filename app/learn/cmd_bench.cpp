// geomatch learn-bench: a training step's and inference's timings at a preset, with the step's
// share of the matrix-multiply peak measured in the same run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <tuple>
#include <torch/csrc/autograd/profiler_legacy.h>

#include "app/command_table.h"
#include "app/learn/learn_commands.h"
#include "core/common/rng.h"
#include "core/model/fused_ops.h"
#include "core/model/predict.h"

namespace geomatch::app {
namespace {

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

// Dense floating-point operations of one training step at `c` (batch included): the forward
// pass's multiply-adds, twice, three times over (backward is about twice the forward).
double StepFlops(const ModelConfig& c) {
  const double n = c.object_points, m = c.hand_points;
  const double h = c.hidden, e = c.embedding, p = c.projection, r = c.ar_hidden;
  double macs = (n + m) * (3 * h + 3 * h * h + h * e) + n * e * p + kNumKeypoints * e * p + n * kNumKeypoints * e;
  // Each AR module's first layer runs as a per-vertex [P + 3] -> R product (GeoMatchNetImpl::ArLogits).
  for (int k = 1; k < kNumKeypoints; ++k) macs += n * ((p + 3) * r + 2 * r * r + r);
  return 3 * 2 * macs * c.batch;
}

// The machine's matrix-multiply rate (FLOP/s) now, on the encoder's widest shape: the median of
// five products (about 35 ms at the paper preset). `y` is preallocated, so it times the
// product, not page faults.
double MatmulPeak(const torch::Tensor& x, const torch::Tensor& w, torch::Tensor& y) {
  std::vector<double> mm;
  for (int s = 0; s < 6; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    torch::mm_out(y, x, w.t());
    if (s > 0) mm.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(mm.begin(), mm.end());
  return 2.0 * x.size(0) * x.size(1) * w.size(0) / mm[mm.size() / 2];
}

// Synthetic clouds (points on a 5 cm sphere) for the object and the hand, and a batch of
// c.batch identical samples with a plausible label pattern.
struct BenchInputs {
  NetObject object;
  NetHand hand;
  GraphBatch batch;
};
BenchInputs MakeBenchInputs(const ModelConfig& c, const torch::Device& device) {
  BenchInputs in;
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
  in.object = MakeNetObject("sphere", cloud(c.object_points), c);
  ModelConfig hand_config = c;
  hand_config.object_points = c.hand_points;
  const NetObject hand_graph = MakeNetObject("hand", cloud(c.hand_points), hand_config);
  in.hand.x = hand_graph.x;
  in.hand.row_ptr = hand_graph.row_ptr;
  in.hand.cols = hand_graph.cols;
  in.hand.values = hand_graph.values;
  for (int i = 0; i < kNumKeypoints; ++i) in.hand.keypoint_vertex[i] = i * 10;
  const int64_t b = c.batch, n = c.object_points, m = c.hand_points;
  in.batch.object_x = in.object.x.unsqueeze(0).expand({b, n, 3}).contiguous();
  in.batch.hand_x = in.hand.x.unsqueeze(0).expand({b, m, 3}).contiguous();
  in.batch.object_adj = BlockDiagonal(std::vector<const NetObject*>(b, &in.object), n);
  in.batch.hand_adj = BlockDiagonal(std::vector<const NetHand*>(b, &in.hand), m);
  const std::vector<int64_t> keypoints(in.hand.keypoint_vertex.begin(), in.hand.keypoint_vertex.end());
  in.batch.keypoints = torch::tensor(keypoints).unsqueeze(0).expand({b, kNumKeypoints}).contiguous();
  in.batch.contacts =
      torch::arange(kNumKeypoints, torch::kLong).mul(7).unsqueeze(0).expand({b, kNumKeypoints}).contiguous();
  in.batch.labels = torch::zeros({b, n, kNumKeypoints});
  in.batch.labels.narrow(1, 0, 20).fill_(1);
  in.batch = in.batch.To(device);
  return in;
}

// Timings at a preset on synthetic clouds (MakeBenchInputs): a training step
// (forward + backward + Adam) per sample, and inference for 4 grasps (network only).
void RunBench(const BenchArgs& a) {
  ModelConfig c = PresetConfig(a.preset);
  c.batch = a.batch;
  torch::manual_seed(0);
  GeoMatchNet net(c);
  const torch::Device device = TrainingDevice();
  net->to(device);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(c.lr).betas({c.beta1, c.beta2}));
  const BenchInputs in = MakeBenchInputs(c, device);
  const NetObject& object = in.object;
  const NetHand& hand = in.hand;
  const GraphBatch& batch = in.batch;
  // Seconds of each timed step: whole, forward (with the loss), backward, optimiser (clip + Adam).
  std::vector<double> times, forward, backward, update;
  auto train_step = [&] {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const LossTerms loss = GeoMatchLoss(net->Forward(batch), batch, c);
    const auto t1 = Clock::now();
    loss.total.backward();
    const auto t2 = Clock::now();
    ClipAndAdamStep(optimizer, c.clip);
    const auto t3 = Clock::now();
    auto s = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    return std::array<double, 4>{s(t0, t3), s(t0, t1), s(t1, t2), s(t2, t3)};
  };
  // The peak is measured just before and just after every timed step, and each step's share is
  // taken against the mean of the two: the machine's speed drifts by 20% and more within a
  // minute, and a peak measured once at the end compared steps with another moment's machine.
  const torch::Tensor peak_x = torch::randn({8192, c.hidden}), peak_w = torch::randn({c.hidden, c.hidden});
  torch::Tensor peak_y = torch::empty({8192, c.hidden});
  std::vector<double> peaks, shares;
  const double flops = StepFlops(c);
  for (int s = 0; s < a.steps + 1; ++s) {
    const std::array<double, 4> t = train_step();
    peaks.push_back(MatmulPeak(peak_x, peak_w, peak_y));
    if (s == 0) continue;  // the first step allocates and warms up
    shares.push_back(flops / t[0] / ((peaks[s - 1] + peaks[s]) / 2));
    times.push_back(t[0]);
    forward.push_back(t[1]);
    backward.push_back(t[2]);
    update.push_back(t[3]);
  }
  if (a.profile) PrintProfile("training step", train_step);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double step = median(times);
  const double peak = median(peaks);
  std::printf("training step on %s, preset %s, batch %d, %d threads: median %.3f s per step, %.3f s per sample; "
              "%.1f GFLOP/s = %.0f%% of the measured matmul peak (median of each step against the peak measured "
              "either side of it; peak median %.1f GFLOP/s)\n",
              device.str().c_str(), c.preset.c_str(), a.batch, torch::get_num_threads(), step, step / a.batch, flops / step / 1e9,
              100 * median(shares), peak / 1e9);
  std::sort(shares.begin(), shares.end());
  std::sort(peaks.begin(), peaks.end());
  std::printf("  share of the peak per step %.0f%%..%.0f%%, peak %.1f..%.1f GFLOP/s\n", 100 * shares.front(),
              100 * shares.back(), peaks.front() / 1e9, peaks.back() / 1e9);
  std::printf("  of which forward and loss %.0f ms, backward %.0f ms, optimiser %.0f ms (medians)\n", 1000 * median(forward),
              1000 * median(backward), 1000 * median(update));
  // What the threads ran with (app/cli_util.h, SetLearnEnvironment): timings depend on it.
  auto setting = [](const char* name) { const char* v = std::getenv(name); return v ? v : "(unset)"; };
  std::printf("  threads: OMP_WAIT_POLICY=%s, OPENBLAS_THREAD_TIMEOUT=%s\n", setting("OMP_WAIT_POLICY"),
              setting("OPENBLAS_THREAD_TIMEOUT"));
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

void AddBenchCommand(CLI::App& app) {
  static BenchArgs b;
  auto* bench = app.add_subcommand("bench", std::string(LearnHelp("learn-bench")));
  bench->add_option("--preset", b.preset, "paper | cpu")->capture_default_str();
  bench->add_option("--batch", b.batch, "batch size")->capture_default_str()->check(CLI::Range(1, 1024));
  bench->add_option("--steps", b.steps, "timed steps after a warm-up one (medians reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  bench->add_flag("--profile", b.profile, "also print the operators that take the time (LibTorch profiler)");
  bench->callback([] { RunBench(b); });
}

}  // namespace geomatch::app
