#pragma once
// Zip archives (LibTorch checkpoints, PyTorch-saved pickles) checked against their own CRC-32s:
// every entry the central directory lists is read through its local header and its checksum
// compared with the recorded one, so a flipped weight byte, a truncated file or a damaged
// directory is found before anything is loaded. Stored and deflated entries; zip64 sizes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace geomatch {

struct ZipEntryCheck {
  std::string name;
  uint64_t size = 0;  // uncompressed bytes
  uint32_t crc = 0;
};

// Throws geomatch::Error "<path>: <problem>" (or "<path>: <context>: <problem>") naming the first
// bad entry, or the directory.
std::vector<ZipEntryCheck> VerifyZipArchive(const std::filesystem::path& path, const std::string& context = "");
// The same on bytes in memory; `what` names them in errors.
std::vector<ZipEntryCheck> VerifyZipBytes(std::string_view bytes, const std::string& what);
// True when the bytes start like a zip archive (a local file header).
bool LooksLikeZip(std::string_view head);

}  // namespace geomatch
