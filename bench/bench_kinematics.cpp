// Forward kinematics and keypoint Jacobians per pose, for every hand that can be loaded.
// Run: build/bench/bench_kinematics [--benchmark_repetitions=9 --benchmark_report_aggregates_only=true]
// Data-set hands are included when GEOMATCH_DATA is set.
#include <benchmark/benchmark.h>

#include "core/common/data_paths.h"
#include "core/common/rng.h"
#include "core/data/catalog.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

std::vector<Eigen::VectorXd> RandomPoses(const HandModel& hand, int count) {
  Rng rng(1);
  std::vector<Eigen::VectorXd> poses;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q = RestPose(hand);
    for (int d = 0; d < hand.NumDof(); ++d) {
      q[kPoseJoints + d] = hand.LowerLimits()[d] + rng.Uniform() * (hand.UpperLimits()[d] - hand.LowerLimits()[d]);
    }
    poses.push_back(q);
  }
  return poses;
}

void BM_ForwardKinematics(benchmark::State& state, std::shared_ptr<HandModel> hand) {
  const auto poses = RandomPoses(*hand, 64);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(LinkTransforms(*hand, poses[i++ % poses.size()]));
  }
  state.SetLabel(std::to_string(hand->NumDof()) + " DOF, " + std::to_string(hand->links().size()) + " links");
}

// FK plus the 3 x (9 + DOF) Jacobians of six points on the six deepest links: what one IK
// residual evaluation costs.
void BM_FkAndSixPointJacobians(benchmark::State& state, std::shared_ptr<HandModel> hand) {
  const auto poses = RandomPoses(*hand, 64);
  const int n = static_cast<int>(hand->links().size());
  size_t i = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& q = poses[i++ % poses.size()];
    const auto T = LinkTransforms(*hand, q);
    for (int k = 0; k < 6; ++k) {
      benchmark::DoNotOptimize(PointJacobian(*hand, T, q, n - 1 - (k % n), Eigen::Vector3d(0.01, 0, 0.02)));
    }
  }
}

}  // namespace

void RegisterBenchmarks() {
  const DataRoot data = DataDir("");
  for (const std::string& name : KnownHands(data)) {
    auto hand = std::make_shared<HandModel>(LoadHand(name, data));
    benchmark::RegisterBenchmark(("FK/" + name).c_str(), BM_ForwardKinematics, hand);
    benchmark::RegisterBenchmark(("FK+6Jacobians/" + name).c_str(), BM_FkAndSixPointJacobians, hand);
  }
}

}  // namespace geomatch
