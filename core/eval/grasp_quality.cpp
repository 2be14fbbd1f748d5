#include "core/eval/grasp_quality.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/common/error.h"
#include "core/geometry/convex_hull.h"

namespace geomatch {
namespace {

constexpr int kWrenchDim = 6;
constexpr double kMinNormalLength = 1e-12;
constexpr char kOriginOutside[] = "the origin is not strictly inside the hull";

// Affine rank: singular values of the centred points against the largest.
int AffineRank(const Eigen::MatrixXd& points) {
  if (points.rows() < 2) return 0;
  const Eigen::MatrixXd centred = points.rowwise() - points.colwise().mean();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(centred).singularValues();
  if (s.size() == 0 || !(s[0] > 0)) return 0;
  int rank = 0;
  while (rank < s.size() && s[rank] > kRankTolerance * s[0]) ++rank;
  return rank;
}

void CheckFinite(const Eigen::MatrixXd& m, const char* what) {
  if (!m.allFinite()) {
    throw Error(std::string("grasp quality: ") + what + " has a NaN or infinite coordinate");
  }
}

// Hull of full-rank points: volume and the smallest facet distance (negative if outside).
HullMetrics FullRankHull(const Eigen::MatrixXd& points) {
  const ConvexHull hull = ComputeConvexHull(points);
  HullMetrics out;
  out.rank = static_cast<int>(points.cols());
  if (!hull.ok) {
    out.note = hull.message;
    return out;
  }
  // Outward unit normal n and offset b with n.x + b = 0 on the facet: the origin is -b inside.
  double nearest = std::numeric_limits<double>::infinity();
  for (double b : hull.offsets) nearest = std::min(nearest, -b);
  out.volume = hull.volume;
  const double reach = points.rowwise().norm().maxCoeff();
  if (nearest > kInsideTolerance * reach) {
    out.offset_min = nearest;
  } else {
    out.note = kOriginOutside;
  }
  return out;
}

// Unit tangents (t1, t2) of a unit normal n, as the header states.
std::pair<Eigen::Vector3d, Eigen::Vector3d> Tangents(const Eigen::Vector3d& n) {
  int axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d t1 = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  return {t1, n.cross(t1)};
}

void CheckOptions(const QualityOptions& options) {
  if (!std::isfinite(options.friction) || options.friction < 0) {
    throw Error("grasp quality: friction must be a finite mu >= 0, got " +
                std::to_string(options.friction));
  }
  if (options.cone_edges < 3) {
    throw Error("grasp quality: cone_edges must be at least 3, got " +
                std::to_string(options.cone_edges));
  }
  if (!std::isfinite(options.torque_scale) || options.torque_scale <= 0) {
    const std::string got = std::to_string(options.torque_scale);
    throw Error("grasp quality: torque_scale must be a positive length (m), got " + got +
                "; GraspIt! uses the object's radius");
  }
  CheckFinite(options.centre, "the torque centre");
}

}  // namespace

HullMetrics OriginHullMetrics(const Eigen::MatrixXd& points) {
  if (points.cols() < 2) {
    throw Error("hull metrics: points need at least 2 dimensions, got " +
                std::to_string(points.cols()));
  }
  CheckFinite(points, "a hull point");
  HullMetrics out;
  out.rank = AffineRank(points);
  if (out.rank < points.cols()) {
    std::ostringstream note;
    note << "the points span " << out.rank << " of " << points.cols() << " dimensions (flat hull)";
    out.note = note.str();
    return out;
  }
  return FullRankHull(points);
}

Eigen::MatrixXd ContactWrenches(const std::vector<QualityContact>& contacts,
                                const QualityOptions& options) {
  CheckOptions(options);
  const int edges = options.friction > 0 ? options.cone_edges : 1;
  Eigen::MatrixXd wrenches(static_cast<Eigen::Index>(contacts.size()) * edges, kWrenchDim);
  Eigen::Index row = 0;
  for (const QualityContact& c : contacts) {
    CheckFinite(c.point, "a contact point");
    CheckFinite(c.normal, "a contact normal");
    if (c.normal.norm() < kMinNormalLength) throw Error("grasp quality: a contact normal is zero");
    const Eigen::Vector3d n = c.normal.normalized();
    const auto [t1, t2] = Tangents(n);
    const Eigen::Vector3d arm = (c.point - options.centre) / options.torque_scale;
    for (int j = 0; j < edges; ++j) {
      const double a = 2 * std::numbers::pi * j / edges;
      const Eigen::Vector3d f = n + options.friction * (std::cos(a) * t1 + std::sin(a) * t2);
      wrenches.row(row).head<3>() = f;
      wrenches.row(row++).tail<3>() = arm.cross(f);
    }
  }
  return wrenches;
}

GraspQuality ComputeGraspQuality(const std::vector<QualityContact>& contacts,
                                 const QualityOptions& options) {
  const Eigen::MatrixXd wrenches = ContactWrenches(contacts, options);
  GraspQuality out;
  out.contacts = static_cast<int>(contacts.size());
  if (contacts.empty()) {
    out.note = "no contacts";
    return out;
  }
  const HullMetrics hull = OriginHullMetrics(wrenches);
  out.rank = hull.rank;
  out.volume = hull.volume;
  out.epsilon = hull.offset_min;
  if (hull.rank < kWrenchDim) {
    out.note = "the wrenches span " + std::to_string(hull.rank) +
               " of 6 dimensions (a flat wrench hull: no force closure)";
  } else if (hull.note == kOriginOutside) {
    out.note = "no force closure: the origin is not strictly inside the wrench hull";
  } else {
    out.note = hull.note;  // empty, or qhull's failure
  }
  return out;
}

std::string DescribeConventions(const QualityOptions& options) {
  const Eigen::Vector3d& c = options.centre;
  std::ostringstream s;
  s << "GWS = convex hull of the union of all contacts' edge wrenches (Ferrari-Canny L1: total "
       "normal force <= 1); Coulomb cone mu = "
    << options.friction << " as " << (options.friction > 0 ? options.cone_edges : 1)
    << " edges of unit normal force; wrench = (f, (p - centre) x f / " << options.torque_scale
    << " m), centre (" << c.x() << ", " << c.y() << ", " << c.z() << ") m; epsilon = radius of "
    << "the largest origin-centred ball in the GWS (0: no force closure or rank < 6); volume = "
       "6-D volume of the GWS";
  return s.str();
}

}  // namespace geomatch
