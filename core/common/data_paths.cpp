#include "core/common/data_paths.h"

#include <cstdlib>

#include "core/common/error.h"

namespace geomatch {

std::filesystem::path AssetsDir() {
  if (const char* env = std::getenv("GEOMATCH_ASSETS"); env && *env) return env;
  return GEOMATCH_ASSETS_DIR;
}

std::optional<std::filesystem::path> DataDir(const std::string& flag) {
  std::string chosen = flag;
  std::string source = "--data";
  if (chosen.empty()) {
    const char* env = std::getenv("GEOMATCH_DATA");
    if (!env || !*env) return std::nullopt;
    chosen = env;
    source = "GEOMATCH_DATA";
  }
  std::filesystem::path dir(chosen);
  if (!std::filesystem::is_directory(dir)) {
    ThrowFileError(dir, "data folder (from " + source + ") does not exist");
  }
  return std::filesystem::absolute(dir).lexically_normal();
}

}  // namespace geomatch
