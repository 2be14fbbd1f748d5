#pragma once
// Hand poses on disk: {"hand": "<name>", "q": [t(3), r6(6), joints...]} (MultiDex layout).
#include <filesystem>

#include "core/hand/hand_model.h"

namespace geomatch {

// Reads and validates q against `hand` (size, finite values, hand name if given).
Eigen::VectorXd ReadPose(const std::filesystem::path& path, const HandModel& hand);
void WritePose(const std::filesystem::path& path, const HandModel& hand, const Eigen::VectorXd& q);

}  // namespace geomatch
