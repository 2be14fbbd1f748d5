#pragma once
// A per-point scalar field (a likelihood map over the network's object cloud) carried onto an
// object's mesh, so it can be drawn as a coloured surface rather than as dots: the mesh refined
// until no edge is long against the cloud's spacing, then each vertex given the inverse-distance
// weighted mean of its nearest cloud points' values.
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/geometry/tri_mesh.h"

namespace geomatch {

// `mesh` with every triangle whose longest edge exceeds `max_edge` split into four at its edge
// midpoints (shared between neighbours, so no cracks), repeated until none is that long or the
// mesh would pass `max_vertices` (the last finished round is kept). The surface is unchanged.
TriMesh Subdivided(const TriMesh& mesh, double max_edge, int max_vertices = 400000);

// At each of `at`'s rows, the inverse-distance weighted mean (weights 1 / d^2) of `values` at
// the `k` nearest `points`; a point that coincides with a sample takes its value. `values` has
// one entry per point. Throws geomatch::Error on a size mismatch, no points, or non-finite values.
std::vector<float> InterpolateField(const Points& points, const std::vector<float>& values,
                                    const Points& at, int k = 4);

}  // namespace geomatch
