#include <gtest/gtest.h>

#include "core/common/rng.h"
#include "core/hand/rotation6d.h"

namespace geomatch {
namespace {

Vector6d Random6d(Rng& rng) {
  Vector6d v;
  for (int i = 0; i < 6; ++i) v[i] = rng.Normal();
  return v;
}

TEST(Rotation6d, RoundTripIsExactForRotations) {
  Rng rng(1);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Quaterniond q(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    EXPECT_TRUE(RotationFrom6d(RotationTo6d(R)).isApprox(R, 1e-12));
  }
}

TEST(Rotation6d, AnyInputGivesAProperRotation) {
  Rng rng(2);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Matrix3d R = RotationFrom6d(Random6d(rng));
    EXPECT_TRUE((R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
}

TEST(Rotation6d, JacobianMatchesCentralDifferences) {
  Rng rng(3);
  for (int t = 0; t < 50; ++t) {
    const Vector6d r = Random6d(rng);
    const Eigen::Matrix<double, 9, 6> J = RotationFrom6dJacobian(r);
    for (int i = 0; i < 6; ++i) {
      const double h = 1e-6;
      Vector6d plus = r, minus = r;
      plus[i] += h;
      minus[i] -= h;
      const Eigen::Matrix3d d = (RotationFrom6d(plus) - RotationFrom6d(minus)) / (2 * h);
      const Eigen::Map<const Eigen::Matrix<double, 9, 1>> vec(d.data());
      EXPECT_LT((J.col(i) - vec).norm(), 1e-6) << "column " << i;
    }
  }
}

}  // namespace
}  // namespace geomatch
