#pragma once
// Area-weighted uniform sampling of a mesh surface, deterministic for a given seed.
#include <cstdint>
#include <vector>

#include "core/common/rng.h"
#include "core/geometry/point_cloud.h"
#include "core/geometry/tri_mesh.h"

namespace geomatch {

struct SurfaceSample {
  PointCloud cloud;        // points on the surface and the normals of their faces
  std::vector<int> faces;  // face index of each point
};

// Draws `count` points, each on a face chosen with probability proportional to its area and
// uniformly inside it. Same mesh, count and seed give the same points on every machine.
// Throws geomatch::Error if the mesh has zero area or count < 1.
SurfaceSample SampleSurface(const TriMesh& mesh, int count, uint64_t seed);


}  // namespace geomatch
