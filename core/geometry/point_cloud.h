#pragma once
// A point cloud with unit normals. Frame and units are the caller's (metres).
#include <Eigen/Core>
#include <vector>

namespace geomatch {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct PointCloud {
  Points points;   // N x 3, metres
  Points normals;  // N x 3 unit vectors, or 0 x 3 when unknown
  int Size() const { return static_cast<int>(points.rows()); }
  bool HasNormals() const { return normals.rows() == points.rows() && points.rows() > 0; }
};

}  // namespace geomatch
