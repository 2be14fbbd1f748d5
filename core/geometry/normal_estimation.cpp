#include "core/geometry/normal_estimation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "core/common/error.h"
#include "core/geometry/kd_tree.h"

namespace geomatch {

Points EstimateNormals(const Points& points, int k) {
  const int n = static_cast<int>(points.rows());
  if (n < 3) throw Error("normal estimation needs at least 3 points, got " + std::to_string(n));
  if (!points.allFinite()) throw Error("normal estimation: the cloud has non-finite points");
  k = std::clamp(k, 3, n);
  const KdTree tree(points);
  const Eigen::Vector3d centroid = points.colwise().mean().transpose();
  Points normals(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points.row(i).transpose();
    const std::vector<int> near = tree.Nearest(p, k);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : near) mean += points.row(j).transpose();
    mean /= static_cast<double>(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j : near) {
      const Eigen::Vector3d d = points.row(j).transpose() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Eigen::Vector3d normal = eig.eigenvectors().col(0);  // smallest eigenvalue first
    if (normal.dot(p - centroid) < 0) normal = -normal;
    normals.row(i) = normal.normalized().transpose();
  }
  return normals;
}

}  // namespace geomatch
