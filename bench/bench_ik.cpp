// Inverse kinematics per grasp, for every hand that has a keypoint file.
// Run: build/bench/bench_ik [--benchmark_repetitions=3 --benchmark_report_aggregates_only=true]
// Data-set hands and objects are included when GEOMATCH_DATA is set.
//
// IK/<hand>         round trip: random reachable poses -> FK keypoints as targets -> solve.
//                   Counters over all solves of the run: median_ms, p95_ms, solved_pct (<= 2 mm).
// IK-surface/<hand>[+pen]
//                   contacts on a real object: the start pose's keypoints projected onto the
//                   surface, pushed 5 mm out; solved without / with the penetration term.
//                   Counters: median_ms, p95_ms, err_mm (median max keypoint error),
//                   pen_mm (median deepest hand point inside the object). +pen-grid: the
//                   penalty reads the object's SdfGrid instead of the tree search.
// SdfGrid/<object>  the penetration term's distance field: making one (nodes are computed when
//                   first used) and one query near the object once its nodes are computed (grid
//                   interpolation), against SurfaceDistance's tree search.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "core/common/data_paths.h"
#include "core/common/rng.h"
#include "core/data/catalog.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/sdf_grid.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/kinematics.h"
#include "core/ik/ik_solver.h"
#include "core/ik/pose_step.h"

namespace geomatch {
namespace {

struct HandCase {
  std::shared_ptr<HandModel> hand;
  KeypointSet keypoints;
};

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

std::vector<IkProblem> RoundTripProblems(const HandCase& c, int count) {
  const HandModel& hand = *c.hand;
  Rng rng(3);
  const auto T_rest = LinkTransforms(hand, RestPose(hand));
  const Eigen::Vector3d palm = T_rest[hand.LinkIndex(c.keypoints.palm_center->link)] * c.keypoints.palm_center->p_link;
  const Eigen::Vector3d approach =
      (KeypointPositions(hand, c.keypoints, T_rest).colwise().mean().transpose() - palm).normalized();
  std::vector<IkProblem> problems;
  for (int k = 0; k < count; ++k) {
    Eigen::VectorXd joints(hand.NumDof());
    for (int d = 0; d < hand.NumDof(); ++d) {
      joints[d] = hand.LowerLimits()[d] + rng.Uniform() * (hand.UpperLimits()[d] - hand.LowerLimits()[d]);
    }
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal()).normalized().toRotationMatrix();
    base.translation() = 0.4 * Eigen::Vector3d(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5);
    IkProblem p;
    p.targets = KeypointPositions(hand, c.keypoints, LinkTransforms(hand, MakePose(hand, base, joints)));
    p.object_centre = Eigen::Vector3d(p.targets.colwise().mean().transpose() + 0.05 * (base.linear() * approach));
    problems.push_back(p);
  }
  return problems;
}

void BM_RoundTrip(benchmark::State& state, HandCase c) {
  const IkSolver solver(*c.hand, c.keypoints);
  const auto problems = RoundTripProblems(c, 64);
  std::vector<double> ms;
  int solved = 0;
  size_t i = 0;
  for (auto _ : state) {
    const IkResult r = solver.Solve(problems[i++ % problems.size()]);
    ms.push_back(1000 * r.seconds);
    solved += r.max_error < 0.002;
  }
  state.counters["median_ms"] = Quantile(ms, 0.5);
  state.counters["p95_ms"] = Quantile(ms, 0.95);
  state.counters["solved_pct"] = 100.0 * solved / std::max<size_t>(1, ms.size());
  state.SetLabel(std::to_string(c.hand->NumDof()) + " DOF");
}

using SurfaceCase = std::shared_ptr<const PoseStepScene>;  // the surface, its grid, its centre

// Contacts a hand could plausibly be asked to reach: start poses facing the object from random
// directions, their keypoints snapped to the nearest surface point and pushed 5 mm out.
std::vector<IkProblem> SurfaceProblems(const IkSolver& solver, const KeypointSet& keypoints,
                                       const std::vector<SurfaceCase>& objects, int count) {
  Rng rng(9);
  std::vector<IkProblem> problems;
  for (int k = 0; k < count; ++k) {
    const PoseStepScene& o = *objects[k % objects.size()];
    const Eigen::Vector3d d = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    IkProblem p;
    p.object_centre = o.centre;
    p.object_surface = &o.surface;
    const Eigen::VectorXd q0 = solver.FacingPose(o.surface, o.centre, o.centre + 0.5 * d, 2 * M_PI * rng.Uniform());
    Eigen::Matrix<double, kNumKeypoints, 3> points, normals;
    SnapToSurface(o.surface, KeypointPositions(solver.hand(), keypoints, LinkTransforms(solver.hand(), q0)), &points,
                  &normals);
    p.targets = ContactTargets(points, normals);
    problems.push_back(p);
  }
  return problems;
}

void BM_Surface(benchmark::State& state, HandCase c, std::vector<SurfaceCase> objects, bool penetration, bool grid) {
  IkOptions options;
  options.penetration = penetration;
  const IkSolver solver(*c.hand, c.keypoints, options);
  auto problems = SurfaceProblems(solver, c.keypoints, objects, 32);
  for (size_t k = 0; k < problems.size() && grid; ++k) problems[k].object_grid = &objects[k % objects.size()]->grid;
  std::vector<double> ms, err, pen;
  size_t i = 0;
  for (auto _ : state) {
    const IkResult r = solver.Solve(problems[i++ % problems.size()]);
    ms.push_back(1000 * r.seconds);
    err.push_back(1000 * r.max_error);
    pen.push_back(1000 * r.max_penetration);
  }
  state.counters["median_ms"] = Quantile(ms, 0.5);
  state.counters["p95_ms"] = Quantile(ms, 0.95);
  state.counters["err_mm"] = Quantile(err, 0.5);
  state.counters["pen_mm"] = Quantile(pen, 0.5);
}

struct GridCase {
  std::shared_ptr<TriMesh> mesh;
  std::shared_ptr<const SurfaceDistance> sdf;
};

void BM_GridBuild(benchmark::State& state, GridCase c) {
  for (auto _ : state) benchmark::DoNotOptimize(SdfGrid(*c.mesh, *c.sdf).size());
}

// One penalty query near the surface (within 2 cm of the object's box), with the gradient.
template <bool kGrid>
void BM_Query(benchmark::State& state, GridCase c) {
  const SdfGrid grid(*c.mesh, *c.sdf);
  const Eigen::AlignedBox3d box = Bounds(*c.mesh);
  Rng rng(5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 1024; ++i) {
    const Eigen::Vector3d u(rng.Uniform(), rng.Uniform(), rng.Uniform());
    points.push_back(box.min() - Eigen::Vector3d::Constant(0.02) + u.cwiseProduct(box.sizes() + Eigen::Vector3d::Constant(0.04)));
  }
  size_t i = 0;
  Eigen::Vector3d g;
  for (auto _ : state) {
    const Eigen::Vector3d& p = points[i++ % points.size()];
    benchmark::DoNotOptimize(kGrid ? grid.Signed(p, &g) : c.sdf->Signed(p, &g));
  }
}

}  // namespace

void RegisterBenchmarks() {
  const DataRoot data = DataDir("");
  std::vector<SurfaceCase> objects;
  const std::vector<std::string> names =
      data ? std::vector<std::string>{"ycb+apple", "ycb+mustard_bottle", "contactdb+cube_medium", "contactdb+cylinder_large"}
           : std::vector<std::string>{"sphere", "box", "cylinder"};
  for (const std::string& name : names) {
    const TriMesh mesh = LoadMesh(ResolveObject(name, data));
    objects.push_back(std::make_shared<const PoseStepScene>(mesh));
    const GridCase g{std::make_shared<TriMesh>(mesh), std::shared_ptr<const SurfaceDistance>(objects.back(), &objects.back()->surface)};
    benchmark::RegisterBenchmark(("SdfGrid/" + name + "/build").c_str(), BM_GridBuild, g)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("SdfGrid/" + name + "/query-grid").c_str(), BM_Query<true>, g);
    benchmark::RegisterBenchmark(("SdfGrid/" + name + "/query-tree").c_str(), BM_Query<false>, g);
  }
  for (const std::string& name : KnownHands(data)) {
    HandCase c{std::make_shared<HandModel>(LoadHand(name, data)), {}};
    const auto file = DefaultKeypointFile(*c.hand);
    if (!file) continue;
    c.keypoints = LoadKeypoints(*file, *c.hand);
    if (!c.keypoints.palm_center) continue;
    benchmark::RegisterBenchmark(("IK/" + name).c_str(), BM_RoundTrip, c);
    benchmark::RegisterBenchmark(("IK-surface/" + name).c_str(), BM_Surface, c, objects, false, false);
    benchmark::RegisterBenchmark(("IK-surface/" + name + "+pen").c_str(), BM_Surface, c, objects, true, false);
    benchmark::RegisterBenchmark(("IK-surface/" + name + "+pen-grid").c_str(), BM_Surface, c, objects, true, true);
  }
}

}  // namespace geomatch
