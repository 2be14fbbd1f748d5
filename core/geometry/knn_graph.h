#pragma once
// The GeoMatch graph over a point cloud (docs/PROTOCOL.md, "Inputs and point clouds"): each point joined to its K nearest
// other points, symmetrised (max(A, A^T)), self-loops added (A + I), row-normalised D^-1 (A + I).
#include <Eigen/SparseCore>

#include "core/geometry/point_cloud.h"

namespace geomatch {

using SparseGraph = Eigen::SparseMatrix<float, Eigen::RowMajor, int>;

constexpr int kGraphNeighbours = 8;

// Throws geomatch::Error for fewer than k + 1 points or non-finite coordinates.
SparseGraph BuildKnnGraph(const Points& points, int k = kGraphNeighbours);

}  // namespace geomatch
