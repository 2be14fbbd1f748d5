#pragma once
// The object's cloud as the network sees it at inference (docs/PROTOCOL.md, "Inputs and point
// clouds"): kInferenceSamples seeded surface samples, then the paper's robustness edits (Table 3):
// Gaussian noise of `noise` metres clipped to one sigma per coordinate, and the table-top cut
// (points below zmin + (zmax - zmin) / 6 dropped, the kept ones repeated in order to refill).
// Mesh frame, metres.
#include <cstdint>

#include "core/geometry/point_cloud.h"
#include "core/geometry/tri_mesh.h"

namespace geomatch {

inline constexpr int kInferenceSamples = 2048;

struct CloudConditions {
  uint64_t seed = 0;    // of the samples (the noise uses seed + 1)
  double noise = 0;     // m; 0: none
  bool partial = false;  // the table-top cut
};

// At least `points` points (the model's object size), in sample order.
PointCloud InferenceCloud(const TriMesh& mesh, const CloudConditions& conditions, int points);

}  // namespace geomatch
