#pragma once
// The hands and objects a batch of grasps needs for the physics test, each loaded once (eval and
// shake-bench), and which batch a report is of.
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/catalog.h"
#include "core/formats/grasps_file.h"
#include "core/sim/shake_test.h"

namespace geomatch::app {

struct GraspAssets {
  std::map<std::string, std::unique_ptr<HandModel>> hands;
  std::map<std::string, SimHand> sim;
  std::map<std::string, SimObject> objects;
};

// What batch a report's grasps come from: a hash of every grasp (hand, object, q) in the order
// evaluated, and how many there are. Shards of one batch share it; eval --merge checks that, and
// dataset from-grasps checks that a report is of the grasps it is given.
nlohmann::json BatchIdentity(const std::vector<GraspEntry>& grasps, const std::string& source);

// What makes two grasps the same test: hand, object and the exact pose bytes.
std::string PoseKey(const GraspEntry& grasp);

// Loads grasp `index`'s hand and object into `assets` unless they are there, and checks its pose.
// Before any physics, and naming `file` and the grasp: an unknown hand or object, a bad URDF or
// mesh, or a degenerate pose is the file's fault, not a failed grasp. With `relative_hands`, a
// URDF path in the grasp is relative to `file` (a grasps file); else it is resolved already.
void LoadGraspAssets(const GraspEntry& grasp, int index, const std::string& file, bool relative_hands,
                     const DataRoot& root, GraspAssets* assets);

}  // namespace geomatch::app
