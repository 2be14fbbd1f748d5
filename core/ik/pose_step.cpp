#include "core/ik/pose_step.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <system_error>
#include <thread>

#include "core/common/error.h"

namespace geomatch {

PoseStepScene::PoseStepScene(const TriMesh& mesh)
    : surface(mesh), grid(mesh, surface, kPenetrationGridCell, kPenetrationGridMargin), centre(Bounds(mesh).center()) {}

std::vector<ChosenPose> SolveAndChooseFirst(const IkSolver& solver, const TouchMeter* touch,
                                            const std::vector<ContactChain>& chains, const PoseStepObject& object,
                                            bool each_approach, const std::vector<size_t>& tries) {
  if (chains.empty()) throw Error("the pose step needs at least one contact chain");
  for (size_t i = 0; i < tries.size(); ++i) {
    if (tries[i] < 1 || tries[i] > chains.size() || (i > 0 && tries[i] < tries[i - 1])) {
      throw Error("the pose step's try counts must ascend within 1.." + std::to_string(chains.size()));
    }
  }
  std::vector<IkResult> solved;
  std::vector<Eigen::VectorXd> poses;
  std::vector<size_t> chain_of, poses_within;  // poses of the first k chains, per k of `tries`
  std::vector<double> seconds_within;
  double seconds = 0;
  for (size_t c = 0, next = 0; c < chains.size() && next < tries.size(); ++c) {
    IkProblem problem = ContactProblem(chains[c].contacts, chains[c].normals);
    problem.weights = chains[c].weights;
    problem.object_centre = object.centre;
    problem.object_surface = object.surface;
    problem.object_grid = object.grid;
    for (IkResult& r : each_approach ? solver.SolveEachApproach(problem) : std::vector<IkResult>{solver.Solve(problem)}) {
      seconds += r.seconds;
      poses.push_back(r.q);
      chain_of.push_back(c);
      solved.push_back(std::move(r));
    }
    for (; next < tries.size() && tries[next] == c + 1; ++next) {
      poses_within.push_back(poses.size());
      seconds_within.push_back(seconds);
    }
  }
  std::vector<GraspTouch> touches(tries.size());
  const std::vector<size_t> best = touch ? touch->BestOfFirst(poses, poses_within, &touches)
                                         : std::vector<size_t>(tries.size(), 0);
  std::vector<ChosenPose> out(tries.size());
  for (size_t i = 0; i < tries.size(); ++i) {
    out[i].chain = chain_of[best[i]];
    out[i].ik = solved[best[i]];
    out[i].touch = touches[i];
    out[i].ik_seconds = seconds_within[i];
  }
  return out;
}

ChosenPose SolveAndChoose(const IkSolver& solver, const TouchMeter* touch, const std::vector<ContactChain>& chains,
                          const PoseStepObject& object, bool each_approach) {
  return std::move(SolveAndChooseFirst(solver, touch, chains, object, each_approach, {chains.size()}).front());
}

std::vector<std::vector<ChosenPose>> SolveAndChooseEachFirst(const IkSolver& solver, const TouchMeter* touch,
                                                             const std::vector<std::vector<ContactChain>>& grasps,
                                                             const PoseStepObject& object, bool each_approach,
                                                             const std::vector<size_t>& tries, int threads) {
  if (threads < 1) throw Error("the pose step needs at least one thread");
  std::vector<std::vector<ChosenPose>> out(grasps.size());
  std::vector<std::exception_ptr> errors(grasps.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t g = next++; g < grasps.size(); g = next++) {
      try {
        // No tries given: the best of all of the grasp's chains.
        out[g] = SolveAndChooseFirst(solver, touch, grasps[g], object, each_approach,
                                     tries.empty() ? std::vector<size_t>{std::max<size_t>(grasps[g].size(), 1)} : tries);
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

std::vector<ChosenPose> SolveAndChooseEach(const IkSolver& solver, const TouchMeter* touch,
                                           const std::vector<std::vector<ContactChain>>& grasps,
                                           const PoseStepObject& object, bool each_approach, int threads) {
  std::vector<ChosenPose> out;
  for (std::vector<ChosenPose>& g : SolveAndChooseEachFirst(solver, touch, grasps, object, each_approach, {}, threads)) {
    out.push_back(std::move(g.front()));
  }
  return out;
}

}  // namespace geomatch
