#include "core/ik/pose_step.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <system_error>
#include <thread>

#include "core/common/error.h"

namespace geomatch {

ChosenPose SolveAndChoose(const IkSolver& solver, const TouchMeter* touch, const std::vector<ContactChain>& chains,
                          const PoseStepObject& object, bool each_approach) {
  if (chains.empty()) throw Error("the pose step needs at least one contact chain");
  std::vector<IkResult> solved;
  std::vector<Eigen::VectorXd> poses;
  std::vector<size_t> chain_of;
  ChosenPose out;
  for (size_t c = 0; c < chains.size(); ++c) {
    IkProblem problem = ContactProblem(chains[c].contacts, chains[c].normals);
    problem.weights = chains[c].weights;
    problem.object_centre = object.centre;
    problem.object_surface = object.surface;
    problem.object_grid = object.grid;
    for (IkResult& r : each_approach ? solver.SolveEachApproach(problem) : std::vector<IkResult>{solver.Solve(problem)}) {
      out.ik_seconds += r.seconds;
      poses.push_back(r.q);
      chain_of.push_back(c);
      solved.push_back(std::move(r));
    }
  }
  const size_t best = touch ? touch->Best(poses, &out.touch) : 0;
  out.chain = chain_of[best];
  out.ik = std::move(solved[best]);
  return out;
}

std::vector<ChosenPose> SolveAndChooseEach(const IkSolver& solver, const TouchMeter* touch,
                                           const std::vector<std::vector<ContactChain>>& grasps,
                                           const PoseStepObject& object, bool each_approach, int threads) {
  if (threads < 1) throw Error("the pose step needs at least one thread");
  std::vector<ChosenPose> out(grasps.size());
  std::vector<std::exception_ptr> errors(grasps.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t g = next++; g < grasps.size(); g = next++) {
      try {
        out[g] = SolveAndChoose(solver, touch, grasps[g], object, each_approach);
      } catch (...) {
        errors[g] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const size_t extra = std::min(grasps.size(), static_cast<size_t>(threads)) - (grasps.empty() ? 0 : 1);
  for (size_t t = 0; t < extra; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {  // no more threads to be had: the ones running do the rest
      break;
    }
  }
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return out;
}

}  // namespace geomatch
