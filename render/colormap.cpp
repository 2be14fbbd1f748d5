#include "render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/common/error.h"

namespace geomatch::render {
namespace {

// Viridis at t = 0, 1/8, ..., 1 (the published palette #440154 ... #FDE725), linearly
// interpolated in between.
constexpr std::array<std::array<float, 3>, 9> kViridis = {{
    {0.267f, 0.004f, 0.329f},
    {0.282f, 0.157f, 0.471f},
    {0.243f, 0.290f, 0.537f},
    {0.192f, 0.408f, 0.557f},
    {0.149f, 0.510f, 0.557f},
    {0.122f, 0.620f, 0.537f},
    {0.208f, 0.718f, 0.475f},
    {0.427f, 0.804f, 0.349f},
    {0.992f, 0.906f, 0.145f}}};
// Blue - white - red.
constexpr std::array<std::array<float, 3>, 5> kDiverging = {{{0.230f, 0.299f, 0.754f},
                                                             {0.552f, 0.690f, 0.996f},
                                                             {0.967f, 0.967f, 0.967f},
                                                             {0.957f, 0.604f, 0.482f},
                                                             {0.706f, 0.016f, 0.150f}}};

template <size_t N>
Eigen::Vector3f Interpolate(const std::array<std::array<float, 3>, N>& table, float t) {
  const float x = t * (N - 1);
  const size_t i = std::min(static_cast<size_t>(x), N - 2);
  const float f = x - static_cast<float>(i);
  const Eigen::Vector3f a(table[i][0], table[i][1], table[i][2]);
  const Eigen::Vector3f b(table[i + 1][0], table[i + 1][1], table[i + 1][2]);
  return a + f * (b - a);
}

}  // namespace

Eigen::Vector3f MapColor(Colormap map, float t) {
  t = std::isfinite(t) ? std::clamp(t, 0.0f, 1.0f) : 0.0f;
  return map == Colormap::kViridis ? Interpolate(kViridis, t) : Interpolate(kDiverging, t);
}

Colormap ColormapFromName(const std::string& name) {
  if (name == "viridis") return Colormap::kViridis;
  if (name == "diverging") return Colormap::kDiverging;
  throw Error("unknown colormap '" + name + "' (valid: viridis, diverging)");
}

}  // namespace geomatch::render
