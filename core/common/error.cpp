#include "core/common/error.h"

namespace geomatch {

void ThrowFileError(const std::filesystem::path& path, const std::string& what) {
  throw Error(path.string() + ": " + what);
}

}  // namespace geomatch
