#pragma once
// Ceres Levenberg-Marquardt settings shared by the least-squares problems over a hand pose (IK,
// grasp synthesis). Include only from translation units that use Ceres.
#include <ceres/ceres.h>

namespace geomatch {

// Damp every direction, not only those with large Jacobian columns (`min_damping` is Ceres's
// min_lm_diagonal): hand problems have more variables than well-determined directions (a
// distal joint near its limit has a tiny column), and Marquardt's diag(J'J) damping alone lets
// steps there run away. Measured on the shadowhand IK round trip: 40% solved with Ceres's
// default 1e-6, 100% with 1e-2. Silent, single-threaded (callers parallelise by process).
inline ceres::Solver::Options PoseSolverOptions(ceres::LinearSolverType linear_solver, int max_iterations,
                                                double min_damping, double function_tolerance) {
  ceres::Solver::Options o;
  o.linear_solver_type = linear_solver;
  o.max_num_iterations = max_iterations;
  o.min_lm_diagonal = min_damping;
  o.jacobi_scaling = false;
  o.function_tolerance = function_tolerance;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  o.logging_type = ceres::SILENT;
  o.num_threads = 1;
  return o;
}

}  // namespace geomatch
