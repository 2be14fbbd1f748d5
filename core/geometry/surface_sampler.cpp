#include "core/geometry/surface_sampler.h"

#include <algorithm>
#include <cmath>

#include "core/common/error.h"

namespace geomatch {



SurfaceSample SampleSurface(const TriMesh& mesh, int count, uint64_t seed) {
  if (count < 1) throw Error("SampleSurface: point count must be at least 1, got " +
                             std::to_string(count));
  std::vector<double> cumulative(mesh.NumFaces());
  double total = 0;
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  if (!(total > 0) || !std::isfinite(total)) {
    throw Error("SampleSurface: mesh has no surface area to sample");
  }
  Rng rng(seed);
  SurfaceSample out;
  out.cloud.points.resize(count, 3);
  out.cloud.normals.resize(count, 3);
  out.faces.resize(count);
  for (int i = 0; i < count; ++i) {
    const double r = rng.Uniform() * total;
    int f = static_cast<int>(std::upper_bound(cumulative.begin(), cumulative.end(), r) -
                             cumulative.begin());
    f = std::min(f, mesh.NumFaces() - 1);
    // Uniform point in a triangle: fold the unit square onto it.
    double u = rng.Uniform(), v = rng.Uniform();
    if (u + v > 1) {
      u = 1 - u;
      v = 1 - v;
    }
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2));
    out.cloud.points.row(i) = (a + u * (b - a) + v * (c - a)).transpose();
    out.cloud.normals.row(i) = FaceNormal(mesh, f).transpose();
    out.faces[i] = f;
  }
  return out;
}

}  // namespace geomatch
