#pragma once
// The continuous 6D rotation of MultiDex poses (docs/PROTOCOL.md, "Inputs and point clouds"): the first two columns of R.
//   a = n(c1), b = n(c2); m = n(a + b), d = n(a - b); x = n(m + d), y = n(m - d), z = x × y.
// Symmetric in c1 and c2, and exact (R -> 6D -> R) for any rotation.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace geomatch {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Eigen::Matrix3d RotationFrom6d(const Vector6d& r6);
Vector6d RotationTo6d(const Eigen::Matrix3d& R);
// d vec(R) / d r6, with vec(R) column-major (R(0,0), R(1,0), R(2,0), R(0,1), ...).
Eigen::Matrix<double, 9, 6> RotationFrom6dJacobian(const Vector6d& r6);

}  // namespace geomatch
