#pragma once
// The pose file: {"hand": "<name>", "q": [t(3), r6(6), joints...]} (MultiDex layout), which
// `geomatch ik` writes (with "object" and its "ik" diagnostics) and `render --q`, `eval --grasps`,
// the inspector and the demo read. A bare q array reads too. One reader and one writer, here.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/hand/hand_model.h"

namespace geomatch {

// Reads and validates q against `hand` (size, finite values, hand name if given).
Eigen::VectorXd ReadPose(const std::filesystem::path& path, const HandModel& hand);
void WritePose(const std::filesystem::path& path, const HandModel& hand, const Eigen::VectorXd& q);
// The same for a hand known by name; `extra` (an object) adds fields such as "object" and "ik".
void WritePose(const std::filesystem::path& path, const std::string& hand, const Eigen::VectorXd& q,
               const nlohmann::json& extra = nlohmann::json::object());

}  // namespace geomatch
