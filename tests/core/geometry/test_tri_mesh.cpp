#include <gtest/gtest.h>

#include "core/geometry/primitives.h"
#include "core/geometry/tri_mesh.h"

namespace geomatch {
namespace {

TEST(Primitives, BoxHasExactAreaVolumeAndBounds) {
  const TriMesh box = MakeBox({0.1, 0.2, 0.3});
  EXPECT_EQ(box.NumFaces(), 12);
  EXPECT_NEAR(SurfaceArea(box), 2 * (0.1 * 0.2 + 0.2 * 0.3 + 0.1 * 0.3), 1e-12);
  EXPECT_NEAR(SignedVolume(box), 0.006, 1e-12);  // positive: faces point outward
  EXPECT_TRUE(Bounds(box).min().isApprox(Eigen::Vector3d(-0.05, -0.1, -0.15)));
}

TEST(Primitives, CurvedShapesApproachAnalyticVolume) {
  EXPECT_NEAR(SignedVolume(MakeSphere(0.05, 48, 96)), 4.0 / 3 * M_PI * std::pow(0.05, 3), 2e-6);
  EXPECT_NEAR(SignedVolume(MakeCylinder(0.03, 0.1, 128)), M_PI * 0.03 * 0.03 * 0.1, 1e-6);
  EXPECT_NEAR(SignedVolume(MakeTorus(0.04, 0.01, 128, 64)), 2 * M_PI * M_PI * 0.04 * 1e-4, 1e-6);
}

TEST(TriMesh, MirroringScaleKeepsOutwardWinding) {
  const TriMesh mirrored = Scaled(MakeBox({1, 1, 1}), {-2, 1, 1});
  EXPECT_NEAR(SignedVolume(mirrored), 2.0, 1e-12);
}

TEST(TriMesh, TransformAndAppend) {
  TriMesh a = MakeBox({1, 1, 1});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 5, 0, 0;
  Append(a, Transformed(MakeBox({1, 1, 1}), T));
  EXPECT_EQ(a.NumFaces(), 24);
  EXPECT_NEAR(SignedVolume(a), 2.0, 1e-12);
  EXPECT_NEAR(Bounds(a).max().x(), 5.5, 1e-12);
}

}  // namespace
}  // namespace geomatch
