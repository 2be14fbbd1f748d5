#pragma once
// Point cloud files. Formats by extension:
//   .ply  PLY with x y z [nx ny nz]; written as binary little-endian float32, read as ascii or
//         binary little-endian (float or double properties).
//   .xyz  plain text, one point per line: "x y z" or "x y z nx ny nz"; '#' starts a comment.
#include <filesystem>

#include "core/geometry/point_cloud.h"

namespace geomatch {

// Throws geomatch::Error naming the file (and line for text) on any malformed, truncated or
// non-finite content.
PointCloud ReadPointCloud(const std::filesystem::path& path);
// Writes atomically (temporary file + rename).
void WritePointCloud(const std::filesystem::path& path, const PointCloud& cloud);

}  // namespace geomatch
