#pragma once
// JSON files with errors that name the file (and line, where the parser knows it).
#include <filesystem>
#include <nlohmann/json.hpp>

namespace geomatch {

nlohmann::json ReadJsonFile(const std::filesystem::path& path);
void WriteJsonFileAtomically(const std::filesystem::path& path, const nlohmann::json& value,
                             int indent = 2);

}  // namespace geomatch
