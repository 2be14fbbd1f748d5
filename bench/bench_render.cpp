// Snapshot cost: one 1280x960 picture of shadowhand + a YCB object + a 2048-point heatmap,
//   Snapshot/process  - `geomatch render` from process start to PNG written (real time),
//   Snapshot/frame    - one more frame in a running renderer, including the read-back.
// Without GEOMATCH_DATA it falls back to gripper3 + the built-in sphere.
// Run: GEOMATCH_DATA=... build/bench/bench_render --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "scene/scene_builder.h"
#include "core/common/data_paths.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace geomatch {
namespace {

struct Setup {
  std::string hand, object;
  DataRoot data;
  std::filesystem::path dir, cloud, scalars;
};

const Setup& GetSetup() {
  static const Setup setup = [] {
    Setup s;
    s.data = DataDir("");
    s.hand = s.data ? "shadowhand" : "gripper3";
    s.object = s.data ? "ycb+mustard_bottle" : "sphere";
    s.dir = std::filesystem::temp_directory_path() / ("geomatch_bench_" + std::to_string(::getpid()));
    std::filesystem::create_directories(s.dir);
    const TriMesh mesh = LoadMesh(ResolveObject(s.object, s.data));
    const PointCloud cloud = SampleSurface(mesh, 2048, 0).cloud;
    s.cloud = s.dir / "cloud.ply";
    s.scalars = s.dir / "scalars.txt";
    WritePointCloud(s.cloud, cloud);
    std::ofstream out(s.scalars);
    for (int i = 0; i < cloud.Size(); ++i) out << cloud.points(i, 2) << "\n";
    return s;
  }();
  return setup;
}

void BM_SnapshotProcess(benchmark::State& state) {
  const Setup& s = GetSetup();
  const std::string out = (s.dir / "snap.png").string();
  std::vector<std::string> args = {GEOMATCH_CLI, "render", "--hand", s.hand, "--object", s.object,
                                   "--cloud", s.cloud.string(), "--scalar", s.scalars.string(),
                                   "--size", "1280x960", "-o", out};
  if (s.data) args.insert(args.end(), {"--data", s.data->string()});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (auto _ : state) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::freopen("/dev/null", "w", stdout);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) state.SkipWithError("geomatch render failed");
  }
  state.SetLabel(s.hand + " + " + s.object + " + 2048-point heatmap, 1280x960");
}

void BM_SnapshotFrame(benchmark::State& state) {
  const Setup& s = GetSetup();
  const HandModel hand = LoadHand(s.hand, s.data);
  render::Scene scene;
  app::HandDrawable(hand).Draw(scene, LinkTransforms(hand, RestPose(hand)), 0.85f);
  app::AddObject(scene, app::ToGeometry(LoadMesh(ResolveObject(s.object, s.data))));
  const PointCloud cloud = ReadPointCloud(s.cloud);
  std::vector<float> z(cloud.Size());
  for (int i = 0; i < cloud.Size(); ++i) z[i] = static_cast<float>(cloud.points(i, 2));
  app::AddHeatmap(scene, cloud.points, z, render::Colormap::kViridis, "z", 0.0015f);
  render::OrbitCamera camera;
  camera.SetView("iso");
  camera.Fit(render::SceneBounds(scene), 1280.0f / 960.0f);
  scene.camera = camera.ToCamera();
  auto context = render::CreateContext("osmesa", {1280, 960});
  render::Renderer renderer(*context);
  renderer.Render(scene, 1280, 960);  // uploads and JIT-compiles outside the timing
  for (auto _ : state) {
    camera.Orbit(0.01f, 0);  // a new view each frame, as in the GUI
    scene.camera = camera.ToCamera();
    benchmark::DoNotOptimize(renderer.Render(scene, 1280, 960));
  }
}

BENCHMARK(BM_SnapshotProcess)->Name("Snapshot/process")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(BM_SnapshotFrame)->Name("Snapshot/frame")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace geomatch

BENCHMARK_MAIN();
