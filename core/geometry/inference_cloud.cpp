#include "core/geometry/inference_cloud.h"

#include <algorithm>
#include <vector>

#include "core/common/rng.h"
#include "core/geometry/surface_sampler.h"

namespace geomatch {

PointCloud InferenceCloud(const TriMesh& mesh, const CloudConditions& a, int points) {
  PointCloud cloud = SampleSurface(mesh, kInferenceSamples, a.seed).cloud;
  if (a.noise > 0) {
    Rng rng(a.seed + 1);
    for (int i = 0; i < cloud.Size(); ++i) {
      for (int k = 0; k < 3; ++k) cloud.points(i, k) += a.noise * std::clamp(rng.Normal(), -1.0, 1.0);
    }
  }
  if (a.partial) {
    const double zmin = cloud.points.col(2).minCoeff(), zmax = cloud.points.col(2).maxCoeff();
    const double cut = zmin + (zmax - zmin) / 6;
    std::vector<int> keep;
    for (int i = 0; i < cloud.Size(); ++i) {
      if (cloud.points(i, 2) >= cut) keep.push_back(i);
    }
    PointCloud kept;
    kept.points.resize(static_cast<Eigen::Index>(keep.size()), 3);
    kept.normals.resize(static_cast<Eigen::Index>(keep.size()), 3);
    for (size_t j = 0; j < keep.size(); ++j) {
      kept.points.row(j) = cloud.points.row(keep[j]);
      kept.normals.row(j) = cloud.normals.row(keep[j]);
    }
    // Refill to the size the model needs by repeating the kept points in order.
    while (kept.Size() < points) {
      const int extra = std::min(points - kept.Size(), static_cast<int>(keep.size()));
      PointCloud grown;
      grown.points.resize(kept.Size() + extra, 3);
      grown.normals.resize(kept.Size() + extra, 3);
      grown.points << kept.points, kept.points.topRows(extra);
      grown.normals << kept.normals, kept.normals.topRows(extra);
      kept = grown;
    }
    cloud = kept;
  }
  return cloud;
}

}  // namespace geomatch
