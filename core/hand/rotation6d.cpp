#include "core/hand/rotation6d.h"

#include <unsupported/Eigen/AutoDiff>

namespace geomatch {
namespace {

template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> From6d(const Eigen::Matrix<Scalar, 6, 1>& r6) {
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  auto n = [](const V3& v) -> V3 { return v / v.norm(); };
  const V3 a = n(r6.template head<3>());
  const V3 b = n(r6.template tail<3>());
  const V3 m = n(V3(a + b));
  const V3 d = n(V3(a - b));
  const V3 x = n(V3(m + d));
  const V3 y = n(V3(m - d));
  Eigen::Matrix<Scalar, 3, 3> R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = x.cross(y);
  return R;
}

}  // namespace

Eigen::Matrix3d RotationFrom6d(const Vector6d& r6) { return From6d<double>(r6); }

Vector6d RotationTo6d(const Eigen::Matrix3d& R) {
  Vector6d r6;
  r6 << R.col(0), R.col(1);
  return r6;
}

// Forward-mode automatic differentiation: exact derivatives of the same formula.
Eigen::Matrix<double, 9, 6> RotationFrom6dJacobian(const Vector6d& r6) {
  using Dual = Eigen::AutoDiffScalar<Vector6d>;
  Eigen::Matrix<Dual, 6, 1> x;
  for (int i = 0; i < 6; ++i) x[i] = Dual(r6[i], 6, i);
  const Eigen::Matrix<Dual, 3, 3> R = From6d<Dual>(x);
  Eigen::Matrix<double, 9, 6> J;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) J.row(3 * c + r) = R(r, c).derivatives().transpose();
  }
  return J;
}

}  // namespace geomatch
