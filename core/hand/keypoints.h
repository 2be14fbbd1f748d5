#pragma once
// Canonical hand keypoints (docs/PROTOCOL.md, "Inputs and point clouds"): N = 6 points, each fixed in a link frame so it moves
// with the joints, picked on the rest-pose hand in a semantically consistent order across hands.
// JSON on disk:
//   {"hand": "<name>", "keypoints": [{"link": "<link>", "point": [x, y, z]}, ... 6 ...],
//    "palm_center": {"link": "<link>", "point": [x, y, z]}}      (palm_center optional)
#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/hand/hand_model.h"

namespace geomatch {

constexpr int kNumKeypoints = 6;
// Two keypoints on one link closer than this are the same point (refused).
constexpr double kMinKeypointSeparation = 0.001;  // m
// A keypoint (or the palm centre) farther than this outside the box around its link's meshes
// (with the links fixed to it) is refused; the bundled files' keypoints are within 3 mm of the surface.
constexpr double kMaxKeypointOffset = 0.01;  // m

struct LinkPoint {
  std::string link;
  Eigen::Vector3d p_link = Eigen::Vector3d::Zero();  // metres, link frame
};

struct KeypointSet {
  std::string hand;
  std::vector<LinkPoint> keypoints;
  std::optional<LinkPoint> palm_center;
};

// Parses and validates against `hand`: exactly kNumKeypoints entries, known links, finite
// coordinates near their link's meshes (kMaxKeypointOffset), hand name matching. Throws geomatch::Error naming the file and the entry.
KeypointSet LoadKeypoints(const std::filesystem::path& path, const HandModel& hand);
// The same from parsed JSON; `where` names the source in messages.
KeypointSet KeypointsFromJson(const nlohmann::json& j, const HandModel& hand, const std::string& where);
nlohmann::json KeypointsToJson(const KeypointSet& set, const std::string& hand);
// Validates the same rules; `where` names the source in messages.
void ValidateKeypoints(const KeypointSet& set, const HandModel& hand, const std::string& where);
// Writes atomically after validating.
void SaveKeypoints(const std::filesystem::path& path, const KeypointSet& set, const HandModel& hand);

// World positions of the keypoints at the given link transforms (kNumKeypoints x 3).
Eigen::Matrix<double, Eigen::Dynamic, 3> KeypointPositions(
    const HandModel& hand, const KeypointSet& set,
    const std::vector<Eigen::Isometry3d>& T_world_links);

}  // namespace geomatch
