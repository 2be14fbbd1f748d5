#pragma once
// Error tiers (see ARCHITECTURE.md): bad user input throws geomatch::Error with a one-line
// message that names the file and the problem; the CLI prints it and exits non-zero.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace geomatch {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "path: what" — the canonical form of a user-facing error about a file.
[[noreturn]] void ThrowFileError(const std::filesystem::path& path, const std::string& what);

}  // namespace geomatch
