#pragma once
// Writes that must never leave a half-written file: data goes to a temporary file in the same
// folder, is flushed and fsync'ed, then renamed over the destination (atomic on POSIX).
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace geomatch {

// Calls `write` with a stream to a temporary file next to `path` (creating missing folders);
// renames it into place only if `write` returns without throwing and the stream is good. Throws
// geomatch::Error otherwise and removes the temporary file.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

void WriteTextAtomically(const std::filesystem::path& path, std::string_view text);

// Checks before any work that a file can be written at `path` (a folder for `is_folder`): writes
// and removes a probe file in the nearest folder that exists, and creates nothing, so a command
// that fails afterwards leaves no trace. Throws geomatch::Error naming the path and the reason
// (read-only folder, a regular file in the way, ...).
void PrepareOutput(const std::filesystem::path& path, bool is_folder = false);

}  // namespace geomatch
