// The physics test's wall time per grasp (8.33 s of protocol time; the goal is >= 20x real
// time per core, i.e. under 0.42 s). Grasps: IK (with the penetration term) on contacts made
// by snapping each hand's start keypoints onto a YCB object, as `geomatch contacts` does.
// Run: GEOMATCH_DATA=../shared/data/gendexgrasp build/bench/bench_sim --benchmark_repetitions=3
// On real grasps, with the verdicts a finer step gives: geomatch shake-bench (docs/PROTOCOL.md).
// Without GEOMATCH_DATA: the bundled gripper2 squeezing the bundled box.
#include <benchmark/benchmark.h>

#include "core/common/data_paths.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "core/sim/shake_test.h"

namespace geomatch {
namespace {

struct Case {
  std::shared_ptr<HandModel> hand;
  std::shared_ptr<HandCollision> collision;
  std::shared_ptr<HandCloud> cloud;
  std::shared_ptr<SimObject> object;
  Eigen::VectorXd q;
};

void BM_ShakeTest(benchmark::State& state, Case c) {
  ShakeResult r;
  for (auto _ : state) r = RunShakeTest(*c.hand, *c.collision, *c.cloud, *c.object, c.q);
  state.counters["x_real_time"] = 8.333 / r.seconds;
  state.SetLabel(std::string(r.success ? "held" : "failed: " + r.failure) + ", " +
                 std::to_string(c.collision->spheres.size()) + " spheres");
}

Case MakeCase(const std::string& hand_name, const std::string& object_name, const DataRoot& data) {
  Case c;
  c.hand = std::make_shared<HandModel>(LoadHand(hand_name, data));
  SimHand sim = PrepareSimHand(*c.hand);
  c.collision = std::make_shared<HandCollision>(std::move(sim.collision));
  c.cloud = std::make_shared<HandCloud>(std::move(sim.cloud));
  c.object = std::make_shared<SimObject>(MakeSimObject(object_name, LoadMesh(ResolveObject(object_name, data))));
  return c;
}

}  // namespace

void RegisterBenchmarks() {
  const DataRoot data = DataDir("");
  if (!data) {
    Case c = MakeCase("gripper2", "box", data);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, -0.06);
    c.q = MakePose(*c.hand, base, Eigen::Vector2d(0.0148, 0.0148));
    benchmark::RegisterBenchmark("Shake/gripper2+box", BM_ShakeTest, c)->Unit(benchmark::kMillisecond);
    return;
  }
  for (const char* name : {"ezgripper", "barrett", "robotiq_3finger", "allegro", "shadowhand"}) {
    Case c = MakeCase(name, "ycb+mustard_bottle", data);
    const KeypointSet keypoints = LoadKeypoints(*DefaultKeypointFile(*c.hand), *c.hand);
    IkOptions options;
    options.penetration = true;
    const IkSolver solver(*c.hand, keypoints, options);
    const SurfaceDistance& sdf = *c.object->distance;
    IkProblem problem;
    problem.object_centre = Bounds(c.object->mesh).center();
    problem.object_surface = &sdf;
    const Eigen::VectorXd q0 = solver.FacingPose(sdf, *problem.object_centre,
                                                 *problem.object_centre + Eigen::Vector3d(0.5, 0, 0), 0);
    Eigen::Matrix<double, kNumKeypoints, 3> points, normals;
    SnapToSurface(sdf, KeypointPositions(*c.hand, keypoints, LinkTransforms(*c.hand, q0)), &points, &normals);
    problem.targets = ContactTargets(points, normals);
    c.q = solver.Solve(problem).q;
    benchmark::RegisterBenchmark((std::string("Shake/") + name + "+ycb+mustard_bottle").c_str(), BM_ShakeTest, c)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace geomatch
