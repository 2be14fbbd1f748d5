// The physics test's wall time per grasp under both protocols and both engines (the paper's
// test simulates 8.33 s, the gravity test 10 s; the goal is 50x real time per core). Grasps: IK
// (with the penetration term) on contacts made by snapping each hand's start keypoints onto a
// YCB object, as `geomatch contacts` does, from three approach directions; each iteration tests
// all three, and the time is per grasp. Run:
//   GEOMATCH_DATA=../shared/data/gendexgrasp build/bench/bench_sim --benchmark_repetitions=3
// On real grasps, with the verdicts a finer step gives: geomatch shake-bench (docs/PROTOCOL.md).
// Without GEOMATCH_DATA: the bundled gripper2 squeezing the bundled box.
#include <benchmark/benchmark.h>

#include "core/common/data_paths.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "core/sim/convex_decomposition.h"
#include "core/sim/shake.h"

namespace geomatch {
namespace {

struct Case {
  std::shared_ptr<HandModel> hand;
  std::shared_ptr<SimHand> sim;
  std::shared_ptr<SimObject> object;
  std::vector<Eigen::VectorXd> q;
};

void BM_ShakeTest(benchmark::State& state, Case c, SimOptions options) {
  int held = 0, runs = 0;
  RunShakeTest(*c.sim, *c.object, c.q.front(), options);  // a first run builds MuJoCo's model
  for (auto _ : state) {
    for (const Eigen::VectorXd& q : c.q) held += RunShakeTest(*c.sim, *c.object, q, options).success;
    ++runs;
  }
  state.SetItemsProcessed(static_cast<int64_t>(runs * c.q.size()));
  // Seconds of protocol per second of wall time, per grasp.
  state.counters["x_real_time"] = benchmark::Counter(ProtocolDuration(options) * c.q.size(), benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::to_string(held / std::max(1, runs)) + " of " + std::to_string(c.q.size()) + " held");
}

Case MakeCase(const std::string& hand_name, const std::string& object_name, const DataRoot& data) {
  Case c;
  c.hand = std::make_shared<HandModel>(LoadHand(hand_name, data));
  c.sim = std::make_shared<SimHand>(PrepareSimHand(*c.hand));
  c.object = std::make_shared<SimObject>(MakeSimObject(object_name, LoadMesh(ResolveObject(object_name, data))));
  ObjectPieces(*c.object);
  return c;
}

void Register(const std::string& name, const Case& c) {
  for (const Protocol p : {Protocol::kGenDexGrasp, Protocol::kGravity}) {
    for (const Engine e : {Engine::kOde, Engine::kMujoco}) {
      const std::string label = std::string("Shake/") + EngineName(e) + "/" + ProtocolName(p) + "/" + name;
      benchmark::RegisterBenchmark(label.c_str(), BM_ShakeTest, c, ProtocolOptions(p, e))->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace

void RegisterBenchmarks() {
  const DataRoot data = DataDir("");
  if (!data) {
    Case c = MakeCase("gripper2", "box", data);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(0, 0, -0.06);
    c.q = {MakePose(*c.hand, base, Eigen::Vector2d(0.0148, 0.0148))};
    Register("gripper2+box", c);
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
    for (const Eigen::Vector3d side : {Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0, -0.3, 0.4)}) {
      const Eigen::VectorXd q0 = solver.FacingPose(sdf, *problem.object_centre, *problem.object_centre + side, 0);
      Eigen::Matrix<double, kNumKeypoints, 3> points, normals;
      SnapToSurface(sdf, KeypointPositions(*c.hand, keypoints, LinkTransforms(*c.hand, q0)), &points, &normals);
      problem.targets = ContactTargets(points, normals);
      c.q.push_back(solver.Solve(problem).q);
    }
    Register(std::string(name) + "+ycb+mustard_bottle", c);
  }
}

}  // namespace geomatch
