#include <gtest/gtest.h>

#include "core/common/rng.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_distance.h"

namespace geomatch {
namespace {

TEST(SurfaceDistance, MatchesTheExactDistanceOfABoxInsideAndOut) {
  // A 6 x 4 x 2 cm box: exact signed distance is known in closed form.
  const Eigen::Vector3d half(0.03, 0.02, 0.01);
  const SurfaceDistance sdf(MakeBox(2 * half));
  Rng rng(5);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(0.08 * (rng.Uniform() - 0.5), 0.06 * (rng.Uniform() - 0.5), 0.04 * (rng.Uniform() - 0.5));
    const Eigen::Vector3d q = p.cwiseAbs() - half;
    const double exact = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    if (std::abs(exact) < 0.002) continue;  // the sign is only reliable beyond the sample spacing
    Eigen::Vector3d gradient;
    const double d = sdf.Signed(p, &gradient);
    EXPECT_EQ(d < 0, exact < 0) << p.transpose();
    EXPECT_NEAR(d, exact, 0.0015) << p.transpose();
    EXPECT_NEAR(gradient.norm(), 1.0, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(SurfaceDistance, GradientPointsOutOfTheSphere) {
  const SurfaceDistance sdf(MakeSphere(0.05, 32, 64));
  Eigen::Vector3d g;
  const double d = sdf.Signed(Eigen::Vector3d(0.03, 0, 0), &g);
  EXPECT_NEAR(d, -0.02, 0.002);
  EXPECT_GT(g.x(), 0.9);
  EXPECT_NEAR(sdf.Signed(Eigen::Vector3d(0, 0, 0.08)), 0.03, 0.002);
}

}  // namespace
}  // namespace geomatch
