#pragma once
// Reads and writes the MultiDex pickles (layouts in core/data/multidex.h) with LibTorch's
// pickle_load / pickle_save, the format of Python's torch.save. The header is LibTorch-free.
//
// LibTorch 1.13's reader rejects a dict with exactly one entry as Python writes it (opcode
// SETITEM); the error says so. Files this module writes are read back by both LibTorch and Python.
#include <filesystem>
#include <string>

#include "core/data/multidex.h"

namespace geomatch {

// Throws geomatch::Error naming the file and the entry on anything unreadable or out of layout.
MultiDexSet ReadMultiDex(const std::filesystem::path& grasps_file, const std::filesystem::path& clouds_file);

// Writes both files atomically; `info` counts grasps per robot and object as MultiDex does.
void WriteMultiDex(const MultiDexSet& set, const std::filesystem::path& grasps_file,
                   const std::filesystem::path& clouds_file);

// 16 hex digits identifying a file's contents (FNV-1a over its bytes).
std::string HashFile(const std::filesystem::path& path);

}  // namespace geomatch
