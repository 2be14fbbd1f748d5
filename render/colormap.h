#pragma once
// Colormaps for per-point scalars: viridis (sequential, for likelihoods) and a blue-white-red
// diverging map (for signed values).
#include <Eigen/Core>
#include <string>

namespace geomatch::render {

enum class Colormap { kViridis, kDiverging };

// t is clamped to [0, 1]; returns rgb in [0, 1].
Eigen::Vector3f MapColor(Colormap map, float t);
// "viridis" or "diverging"; throws geomatch::Error listing the names otherwise.
Colormap ColormapFromName(const std::string& name);

}  // namespace geomatch::render
