#include "core/common/hash.h"

#include <cstdint>
#include <cstdio>

namespace geomatch {

uint64_t HashValue(std::string_view text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string HashText(std::string_view text) {
  const uint64_t h = HashValue(text);
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace geomatch
