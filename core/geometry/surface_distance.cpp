#include "core/geometry/surface_distance.h"

#include <cmath>

#include "core/geometry/surface_sampler.h"

namespace geomatch {

SurfaceDistance::SurfaceDistance(const TriMesh& mesh, int samples, uint64_t seed)
    : surface_(SampleSurface(mesh, samples, seed).cloud), tree_(surface_.points) {}

double SurfaceDistance::Signed(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  // Distance from the nearest sample; the sign from the few nearest samples' faces together: a
  // point just outside an edge or corner can have its single nearest sample on a face whose
  // plane it lies in, and that sample alone would call it inside.
  std::vector<double> d2;
  const std::vector<int> near = tree_.Nearest(p, kSignSamples, &d2);
  double side = 0;
  for (int i : near) side += (p - surface_.points.row(i).transpose()).dot(surface_.normals.row(i).transpose());
  const Eigen::Vector3d offset = p - surface_.points.row(near[0]).transpose();
  const double d = std::sqrt(d2[0]);
  const double sign = side < 0 ? -1.0 : 1.0;
  if (gradient) *gradient = d > 1e-9 ? Eigen::Vector3d(sign * offset / d) : Eigen::Vector3d(surface_.normals.row(near[0]).transpose());
  return sign * d;
}

void SurfaceDistance::Closest(const Eigen::Vector3d& p, Eigen::Vector3d* point, Eigen::Vector3d* normal) const {
  const int i = tree_.NearestOne(p);
  if (point) *point = surface_.points.row(i).transpose();
  if (normal) *normal = surface_.normals.row(i).transpose();
}

}  // namespace geomatch
