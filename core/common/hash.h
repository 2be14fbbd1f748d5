#pragma once
// A short content hash (64-bit FNV-1a as 16 hex digits): data-set ids, batch identities, cache
// keys. Not for security; stable across builds and machines.
#include <cstdint>
#include <string>
#include <string_view>

namespace geomatch {

std::string HashText(std::string_view text);
// The same hash as a number (a seed from a text key).
uint64_t HashValue(std::string_view text);

}  // namespace geomatch
