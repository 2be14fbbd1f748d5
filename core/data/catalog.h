#pragma once
// Resolves hand and object names to files. Names come from two places:
//   - the project's assets: assets/hands/<name>/<name>.urdf, assets/objects/<name>.obj;
//   - the outside data set (--data / GEOMATCH_DATA, GenDexGrasp layout): hands listed in
//     urdf/urdf_assets_meta.json, objects "<dataset>+<name>" at object/<dataset>/<name>/<name>.stl.
// Anything that is an existing file path is used as it is.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/hand/hand_model.h"
#include "core/hand/hand_ref.h"

namespace geomatch {

struct HandSource {
  std::string name;
  std::filesystem::path urdf;
  std::vector<std::filesystem::path> mesh_roots;
  HandProfile profile;
};

using DataRoot = std::optional<std::filesystem::path>;

// Throws geomatch::Error "unknown hand 'x' (known: ...)" when nothing matches.
HandSource ResolveHand(const std::string& name_or_urdf, const DataRoot& data);
HandModel LoadHand(const std::string& name_or_urdf, const DataRoot& data);
std::vector<std::string> KnownHands(const DataRoot& data);

// Hand references in files (HandRefFor, ResolveHandRef, HandMatches): core/hand/hand_ref.h.

// The hand's keypoint file: its profile's "keypoints" entry, else assets/keypoints/<name>.json;
// nullopt when neither exists.
std::optional<std::filesystem::path> DefaultKeypointFile(const HandModel& hand);
// The keypoint file a command uses: `given` (--keypoints) when not empty, else the hand's
// default; throws geomatch::Error saying how to make one when there is neither.
std::filesystem::path KeypointFileFor(const HandModel& hand, const std::string& given);

std::filesystem::path ResolveObject(const std::string& name_or_mesh, const DataRoot& data);
std::vector<std::string> KnownObjects(const DataRoot& data);

}  // namespace geomatch
