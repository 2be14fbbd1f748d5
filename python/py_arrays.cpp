#include "python/py_arrays.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/common/error.h"

namespace geomatch::python {
namespace {

// A float64 view of `a` (any numeric dtype converts; strings, objects and bools do not).
py::array_t<double, py::array::c_style> Numeric(const py::handle& a, const std::string& what) {
  py::array arr;
  try {
    arr = py::array::ensure(a);
  } catch (const py::error_already_set&) {
    throw Error(what + " must be a numeric array");
  }
  if (!arr) throw Error(what + " must be a numeric array");
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw Error(what + " must be a numeric array, not dtype " + std::string(py::str(arr.dtype())));
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
}

std::string Shape(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void CheckFinite(const double* p, py::ssize_t n, const std::string& what) {
  for (py::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) throw Error(what + " has a non-finite value at flat index " + std::to_string(i));
  }
}

}  // namespace

Eigen::VectorXd PoseVector(const py::handle& q, int size, const std::string& hand, const std::string& what) {
  const auto a = Numeric(q, what);
  if (a.ndim() != 1 || a.shape(0) != size) {
    throw Error(what + " has shape " + Shape(a) + ", hand '" + hand + "' needs (" + std::to_string(size) + ",) (3 + 6 + " +
                std::to_string(size - 9) + " joints)");
  }
  CheckFinite(a.data(), a.size(), what);
  return Eigen::Map<const Eigen::VectorXd>(a.data(), size);
}

std::vector<Eigen::VectorXd> PoseRows(const py::handle& qs, int size, const std::string& hand) {
  const auto a = Numeric(qs, "qs");
  if (a.ndim() == 1) return {PoseVector(qs, size, hand)};
  if (a.ndim() != 2 || a.shape(1) != size || a.shape(0) < 1) {
    throw Error("qs has shape " + Shape(a) + ", hand '" + hand + "' needs (B, " + std::to_string(size) + ")");
  }
  CheckFinite(a.data(), a.size(), "qs");
  std::vector<Eigen::VectorXd> rows;
  for (py::ssize_t b = 0; b < a.shape(0); ++b) rows.push_back(Eigen::Map<const Eigen::VectorXd>(a.data(b, 0), size));
  return rows;
}

Eigen::Matrix<double, 6, 3> KeypointMatrix(const py::handle& x, const std::string& what) {
  const auto a = Numeric(x, what);
  if (a.ndim() != 2 || a.shape(0) != 6 || a.shape(1) != 3) throw Error(what + " has shape " + Shape(a) + ", needs (6, 3)");
  CheckFinite(a.data(), a.size(), what);
  return Eigen::Map<const Eigen::Matrix<double, 6, 3, Eigen::RowMajor>>(a.data());
}

std::vector<double> WeightVector(const py::handle& x) {
  const auto a = Numeric(x, "weights");
  if (a.ndim() != 1 || a.shape(0) != 6) throw Error("weights has shape " + Shape(a) + ", needs (6,)");
  CheckFinite(a.data(), a.size(), "weights");
  std::vector<double> w(a.data(), a.data() + 6);
  for (double v : w) {
    if (v < 0) throw Error("weights must be non-negative");
  }
  return w;
}

py::array_t<double> ToArray(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

py::array_t<double> ToArray(const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<double> ToArray(const Eigen::MatrixXd& m) {
  py::array_t<double> out({m.rows(), m.cols()});
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(), m.rows(), m.cols()) = m;
  return out;
}

py::array_t<int64_t> ToIntArray(const Eigen::MatrixXi& m) {
  py::array_t<int64_t> out({m.rows(), m.cols()});
  Eigen::Map<Eigen::Matrix<int64_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.mutable_data(), m.rows(), m.cols()) =
      m.cast<int64_t>();
  return out;
}

py::array_t<double> TransformsArray(const std::vector<Eigen::Isometry3d>& T) {
  py::array_t<double> out({static_cast<py::ssize_t>(T.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto a = out.mutable_unchecked<3>();
  for (size_t l = 0; l < T.size(); ++l) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) a(l, r, c) = T[l].matrix()(r, c);
    }
  }
  return out;
}

}  // namespace geomatch::python
