#pragma once
// Opening what a user names as input: only a regular file (a FIFO with no writer would block in
// open(), and /dev/zero never ends), read within a size cap that the error names.
#include <cstddef>
#include <filesystem>
#include <string>

namespace geomatch {

// The cap of text inputs (JSON, URDF, JSONL, PLY, keypoint files): 256 MiB. The largest files
// the tool writes are data-set grasp logs, about 1 KiB a record.
inline constexpr size_t kMaxTextInputBytes = size_t{256} << 20;
// The cap of binary inputs (meshes, checkpoints, pickles): 4 GiB.
inline constexpr size_t kMaxBinaryInputBytes = size_t{4} << 30;

// Throws geomatch::Error naming the file unless it is a regular file (after symlinks) of at most
// `max_bytes`: "no such file", "is a folder", "is a FIFO, not a regular file", ...
void CheckInputFile(const std::filesystem::path& path, size_t max_bytes = kMaxBinaryInputBytes);

// The whole file, after CheckInputFile; the read stops at the cap too (a file that grows while
// read).
std::string ReadInputFile(const std::filesystem::path& path, size_t max_bytes = kMaxTextInputBytes);

// Throws geomatch::Error naming the path unless it is missing or a regular file: what a writer
// may replace (a device such as /dev/null, a FIFO or a folder must never be renamed over).
void CheckReplaceable(const std::filesystem::path& path);

}  // namespace geomatch
