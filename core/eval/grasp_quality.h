#pragma once
// Grasp quality as GraspIt! gives it (docs/PROTOCOL.md, "Grasp quality"): the Ferrari–Canny
// epsilon and the volume of the grasp wrench space (GWS), from contact points and normals alone.
//
// Frames and units: every point, normal and the torque reference point are in one frame (the
// world frame, metres). A wrench is (f, tau / L): f is a contact force in units of the contact's
// normal force (dimensionless), tau = (p - centre) x f its torque about `centre` (m), and L the
// torque scale (m), so both halves are dimensionless and so are epsilon and volume.
//
// Conventions (DescribeConventions prints them with the options' values):
//  - each contact's Coulomb cone (coefficient mu) is linearised by `cone_edges` edges
//    f_j = n + mu (cos a_j t1 + sin a_j t2), a_j = 2 pi j / cone_edges, each with unit normal
//    force; n is the unit inward normal, t1 = unit(n x e) with e the coordinate axis least aligned
//    with n, t2 = n x t1. A frictionless contact (mu = 0) gives the single edge f = n.
//  - the GWS is the convex hull of the UNION of all contacts' edge wrenches: GraspIt!'s default,
//    the space Ferrari & Canny (1992) call L1 (the normal force magnitudes sum to at most 1).
//    Issue 46 labels the union "L-infinity" and the Minkowski sum "L1"; that is the reverse of
//    Ferrari & Canny's naming, which this code and its documents follow.
//  - epsilon is the radius of the largest origin-centred ball inside the GWS: the smallest
//    disturbance wrench the grasp resists in its worst direction per unit of total normal force.
//    It is 0 when the origin is not strictly inside the hull (no force closure) and when the
//    wrenches do not span all 6 dimensions. volume is the 6-D volume of the hull, 0 if rank < 6.
//
// Errors: inputs that are not numbers (NaN or infinite), a zero normal, mu < 0, cone_edges < 3 or
// torque_scale <= 0 throw geomatch::Error. A grasp without quality (no contacts, a flat wrench set,
// no force closure, or a hull qhull cannot build) returns zeros and says why in `note`.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace geomatch {

struct QualityContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    // world, m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // into the object (the push); normalised here
};

struct QualityOptions {
  double friction = 1.0;    // Coulomb mu; the caller passes the physics protocol's
  int cone_edges = 8;       // edges of each linearised cone (>= 3)
  double torque_scale = 0;  // m; no default: GraspIt! uses the object's radius about its centre
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // torque reference, world (centre of mass)
};

struct GraspQuality {
  double epsilon = 0;  // Ferrari–Canny L1 epsilon (dimensionless)
  double volume = 0;   // 6-D volume of the GWS (dimensionless)
  int rank = 0;        // dimension of the affine hull of the edge wrenches (6 for a solid hull)
  int contacts = 0;
  std::string note;  // empty when epsilon > 0; otherwise why it is 0
};

GraspQuality ComputeGraspQuality(const std::vector<QualityContact>& contacts,
                                 const QualityOptions& options);

// The edge wrenches the quality is the hull of: one row (f, tau / L) per cone edge, contact by
// contact (cone_edges rows each, or 1 when mu = 0). Validates as ComputeGraspQuality does.
Eigen::MatrixXd ContactWrenches(const std::vector<QualityContact>& contacts,
                                const QualityOptions& options);

// One line naming the conventions above with the options' values, for reports.
std::string DescribeConventions(const QualityOptions& options);

// The convex hull of a point set of any dimension d >= 2 (rows = points), seen from the origin.
struct HullMetrics {
  double offset_min = 0;  // distance from the origin to the nearest facet; 0 unless strictly inside
  double volume = 0;      // d-dimensional volume; 0 when rank < d
  int rank = 0;           // dimension of the points' affine hull (0 for one point or none)
  std::string note;       // empty when the hull is solid and holds the origin; otherwise why not
};
// The origin counts as inside when it is farther than this from every facet, relative to the
// largest distance of a point from the origin (closer is within qhull's rounding).
inline constexpr double kInsideTolerance = 1e-10;
// Singular values of the centred points below this fraction of the largest count as rank lost.
inline constexpr double kRankTolerance = 1e-9;
// Throws geomatch::Error for non-finite coordinates or fewer than 2 columns.
HullMetrics OriginHullMetrics(const Eigen::MatrixXd& points);

}  // namespace geomatch
