#include "core/ik/pose_step.h"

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

}  // namespace geomatch
