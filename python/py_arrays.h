#pragma once
// NumPy conversions for the geomatch module: checked inputs (shape, numeric dtype, finite values;
// geomatch::Error otherwise, which Python sees as geomatch.Error) and arrays out. Eigen matrices
// are row-major copies only where NumPy's layout differs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>


namespace geomatch::python {

namespace py = pybind11;

// A pose of `size` values (a 1-D array or sequence); `hand` names the hand in errors.
Eigen::VectorXd PoseVector(const py::handle& q, int size, const std::string& hand, const std::string& what = "q");
// Rows of a (B, size) array (a single pose is B = 1).
std::vector<Eigen::VectorXd> PoseRows(const py::handle& qs, int size, const std::string& hand);
// A (6, 3) array of points or normals; `what` names it in errors.
Eigen::Matrix<double, 6, 3> KeypointMatrix(const py::handle& a, const std::string& what);
// Six finite, non-negative weights.
std::vector<double> WeightVector(const py::handle& a);

py::array_t<double> ToArray(const Eigen::VectorXd& v);
py::array_t<double> ToArray(const std::vector<double>& v);
py::array_t<double> ToArray(const Eigen::MatrixXd& m);
py::array_t<int64_t> ToIntArray(const Eigen::MatrixXi& m);
// (n, 4, 4) homogeneous transforms.
py::array_t<double> TransformsArray(const std::vector<Eigen::Isometry3d>& T);


}  // namespace geomatch::python
