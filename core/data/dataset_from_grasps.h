#pragma once
// A grasp data set made from a grasps file and its physics verdicts (`geomatch dataset
// from-grasps`). Each grasp becomes a record: kept when it held under every protocol given,
// rejected otherwise. Hands (keypoints, joints) and object clouds come from the data set the
// grasps were made from, so labels and training see the same objects.
//
// What it is for: the poses GeoMatch's pose step reaches from a data set's own contacts
// (`baseline --method true-contacts`), kept where they hold, are training data whose contacts
// the pose step can turn into a grasp that holds (docs/PROTOCOL.md, "Training data the pose step
// can reproduce").
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/grasp_dataset.h"
#include "core/formats/grasps_file.h"

namespace geomatch {

// One physics test's verdict on every grasp of the file, in file order.
struct GraspVerdicts {
  std::string protocol;
  std::vector<bool> held;
};

struct FromGraspsCount {
  int kept = 0, grasps = 0;
};

// Grasp i's hand and object as `like`'s manifest names them (the caller resolves URDF and mesh
// paths to those names).
struct GraspKeys {
  std::string hand, object;
};

// Writes the data set folder `out` (which must not exist; see CreateDatasetFolder). `provenance`
// goes into the manifest's generator beside `like`'s id and the protocols. Throws geomatch::Error
// naming `grasps_file` and the grasp for a hand or object `like` does not have or a pose of the
// wrong size, and for verdicts of another length. Returns kept and grasps per hand.
std::map<std::string, FromGraspsCount> WriteDatasetFromGrasps(const GraspDataset& like,
                                                              const std::vector<GraspEntry>& grasps,
                                                              const std::vector<GraspKeys>& keys,
                                                              const std::vector<GraspVerdicts>& verdicts,
                                                              const std::string& grasps_file,
                                                              const nlohmann::json& provenance,
                                                              const std::filesystem::path& out);

}  // namespace geomatch
