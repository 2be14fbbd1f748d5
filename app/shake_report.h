#pragma once
// The `--eval` of predict and baseline: the shake test on each grasp of one hand and object,
// a line per grasp and a total.
#include <Eigen/Core>
#include <ostream>
#include <string>
#include <vector>

#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_model.h"

namespace geomatch::app {

// Returns how many held. `labels` name the grasps in the lines ("rank 20", "grasp 3").
int ShakeAndReport(const HandModel& hand, const TriMesh& mesh, const std::string& object,
                   const std::vector<Eigen::VectorXd>& poses, const std::vector<std::string>& labels, std::ostream& out);

}  // namespace geomatch::app
