#pragma once
// Where the project finds its inputs: the bundled assets folder (project-authored) and the
// optional outside data set (GenDexGrasp layout) named by --data or GEOMATCH_DATA.
#include <filesystem>
#include <optional>
#include <string>

namespace geomatch {

// The project's assets folder: $GEOMATCH_ASSETS if set, else the source tree's assets/.
std::filesystem::path AssetsDir();

// The outside data set root: `flag` if non-empty, else $GEOMATCH_DATA, else nullopt.
// Throws if the chosen folder does not exist.
std::optional<std::filesystem::path> DataDir(const std::string& flag = "");

}  // namespace geomatch
