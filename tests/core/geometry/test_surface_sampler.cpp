#include <gtest/gtest.h>

#include "core/common/error.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_sampler.h"

namespace geomatch {
namespace {

TEST(SurfaceSampler, SameSeedSamePointsOtherSeedOtherPoints) {
  const TriMesh sphere = MakeSphere(0.05);
  const SurfaceSample a = SampleSurface(sphere, 2048, 3);
  const SurfaceSample b = SampleSurface(sphere, 2048, 3);
  const SurfaceSample c = SampleSurface(sphere, 2048, 4);
  EXPECT_EQ(a.cloud.points, b.cloud.points);
  EXPECT_FALSE(a.cloud.points.isApprox(c.cloud.points));
}

TEST(SurfaceSampler, PointsLieOnTheirFacesWithOutwardUnitNormals) {
  const TriMesh box = MakeBox({0.1, 0.2, 0.4});
  const SurfaceSample s = SampleSurface(box, 5000, 1);
  for (int i = 0; i < s.cloud.Size(); ++i) {
    const Eigen::Vector3d p = s.cloud.points.row(i);
    const Eigen::Vector3d n = s.cloud.normals.row(i);
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    // On a box face: the coordinate along the normal equals the half-extent there.
    const Eigen::Vector3d half(0.05, 0.1, 0.2);
    EXPECT_NEAR(p.dot(n), half.dot(n.cwiseAbs()), 1e-12);
  }
}

TEST(SurfaceSampler, FacesAreChosenInProportionToArea) {
  // Box 0.1 x 0.2 x 0.4: the two x-faces hold 0.08 of 0.28 area units -> 2/7 of the points.
  const TriMesh box = MakeBox({0.1, 0.2, 0.4});
  const SurfaceSample s = SampleSurface(box, 70000, 9);
  int on_x = 0;
  for (int i = 0; i < s.cloud.Size(); ++i) on_x += std::abs(s.cloud.normals(i, 0)) > 0.5;
  EXPECT_NEAR(on_x / 70000.0, 0.4 * 0.2 * 2 / (2 * (0.02 + 0.08 + 0.04)), 0.01);
}

TEST(SurfaceSampler, RejectsZeroAreaAndBadCount) {
  TriMesh flat;
  flat.vertices.setZero(3, 3);
  flat.faces.resize(1, 3);
  flat.faces << 0, 1, 2;
  EXPECT_THROW(SampleSurface(flat, 10, 0), Error);
  EXPECT_THROW(SampleSurface(MakeBox({1, 1, 1}), 0, 0), Error);
}

}  // namespace
}  // namespace geomatch
