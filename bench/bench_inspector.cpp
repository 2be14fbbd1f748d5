// The inspector as a grasp debugger (InspectorState, no window): opening a grasps file of 304
// grasps with its eval report as the table (target: at most 1 s), and choosing another row until
// its hand, object and pose are in the scene (target: at most 200 ms; the background recording
// is not started: record_on_select off). Grasps: both bundled hands on the four bundled objects,
// 38 each; the report's records are made up (the table reads them, no physics runs).
//   Inspector/OpenTable      OpenGrasps(grasps, report)
//   Inspector/SwitchRow/warm SelectGrasp + BuildScene, cycling through rows of every hand and
//                            object, all loaded before
//   Inspector/SwitchRow/cold the same for a row whose hand and object were never loaded
//   Inspector/SwitchRow/drawn the warm switch and the picture drawn (OSMesa, the viewport's
//                            800 x 774 pixels at 1280 x 800): what a person waits for
// Run: build/bench/bench_inspector --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include "app/inspector/inspector_state.h"
#include "core/data/catalog.h"
#include "core/formats/grasps_file.h"
#include "core/formats/report_file.h"
#include "core/hand/kinematics.h"
#include "render/gl_context.h"
#include "render/renderer.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;

constexpr int kPerPair = 38;  // 2 hands x 4 objects x 38 = 304 grasps

struct Files {
  fs::path dir, grasps, report;
};

// The grasps file and a report of it; each hand's rest pose, moved and turned a little per grasp.
const Files& GetFiles() {
  static const Files files = [] {
    Files f;
    f.dir = fs::temp_directory_path() / ("geomatch_bench_inspector_" + std::to_string(::getpid()));
    fs::create_directories(f.dir);
    f.grasps = f.dir / "grasps.json";
    f.report = f.dir / "report.json";
    GraspsFile file;
    EvalReport report;
    const char* causes[] = {"", "push", "penetration", "", "blow-up"};
    for (const char* hand_name : {"gripper2", "gripper3"}) {
      const HandModel hand = LoadHand(hand_name, std::nullopt);
      for (const char* object : {"box", "cylinder", "sphere", "torus"}) {
        for (int k = 0; k < kPerPair; ++k) {
          Eigen::Isometry3d base(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ()));
          base.translation() = Eigen::Vector3d(0.001 * k, 0, -0.06);
          GraspEntry g;
          g.hand = hand_name;
          g.object = object;
          g.method = k % 2 ? "random" : "approach";
          g.q = MakePose(hand, base, hand.RestJoints());
          GraspOutcome o;
          o.index = static_cast<int>(file.grasps.size());
          o.hand = g.hand;
          o.object = g.object;
          o.method = *g.method;
          o.cause = causes[k % 5];
          o.success = o.cause.empty();
          o.lost_at = o.cause == "push" ? k % 6 : -1;
          o.displacement[k % 6] = 0.001 * k;
          o.q = g.q;
          o.epsilon = 0.001 * k;
          o.volume = 1e-6 * k;
          o.trials_count = 10;
          o.trials_held = k % 11;
          report.grasps.push_back(o);
          file.grasps.push_back(std::move(g));
        }
      }
    }
    WriteGraspsFile(f.grasps, file);
    report.batch = MakeBatchId(file.grasps, f.grasps.string());
    WriteReport(f.report, report);
    return f;
  }();
  return files;
}

void BM_OpenTable(benchmark::State& state) {
  const Files& f = GetFiles();
  for (auto _ : state) {
    app::InspectorState s(std::nullopt);
    s.OpenGrasps(f.grasps, f.report);
    benchmark::DoNotOptimize(s.grasps().VisibleRows().size());
  }
  state.SetLabel(std::to_string(2 * 4 * kPerPair) + " grasps");
}

// Rows that change hand or object at every step: k-th of each hand/object pair in turn.
int RowOf(int step) {
  const int pair = step % 8;
  return pair * kPerPair + (step / 8) % kPerPair;
}

void BM_SwitchRowWarm(benchmark::State& state) {
  const Files& f = GetFiles();
  app::InspectorState s(std::nullopt);
  s.record_on_select = false;
  s.OpenGrasps(f.grasps, f.report);
  for (int step = 0; step < 8; ++step) s.SelectGrasp(RowOf(step));  // every hand and object loaded
  int step = 8;
  for (auto _ : state) {
    s.SelectGrasp(RowOf(step++));
    benchmark::DoNotOptimize(s.BuildScene().meshes.size());
  }
}

void BM_SwitchRowCold(benchmark::State& state) {
  const Files& f = GetFiles();
  int step = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto s = std::make_unique<app::InspectorState>(std::nullopt);
    s->record_on_select = false;
    s->OpenGrasps(f.grasps, f.report);
    state.ResumeTiming();
    s->SelectGrasp(RowOf(step++));
    benchmark::DoNotOptimize(s->BuildScene().meshes.size());
    state.PauseTiming();
    s.reset();
    state.ResumeTiming();
  }
}

void BM_SwitchRowDrawn(benchmark::State& state) {
  const Files& f = GetFiles();
  app::InspectorState s(std::nullopt);
  s.record_on_select = false;
  s.OpenGrasps(f.grasps, f.report);
  auto context = render::CreateContext("osmesa", {64, 64});
  render::Renderer renderer(*context);
  for (int step = 0; step < 8; ++step) {
    s.SelectGrasp(RowOf(step));
    renderer.RenderToTexture(s.BuildScene(), 800, 774);  // every mesh uploaded once
  }
  s.FitView(800.0f / 774.0f);
  int step = 8;
  for (auto _ : state) {
    s.SelectGrasp(RowOf(step++));
    renderer.Render(s.BuildScene(), 800, 774);
  }
}

BENCHMARK(BM_OpenTable)->Name("Inspector/OpenTable")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SwitchRowWarm)->Name("Inspector/SwitchRow/warm")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SwitchRowCold)->Name("Inspector/SwitchRow/cold")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SwitchRowDrawn)->Name("Inspector/SwitchRow/drawn")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace geomatch

BENCHMARK_MAIN();
