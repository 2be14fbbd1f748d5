#pragma once
// Convex hulls of point sets in any dimension from 2 to 8, through reentrant qhull: the facets'
// hyperplanes, their vertices (triangulated), and the volume. One qhull run per call; qhull's
// messages go to a memory stream and its errors come back as a code, never as a longjmp through
// C++ frames or a message on stderr. Used by the MuJoCo engine's convex pieces (3-D) and by the
// grasp-quality wrench spaces (6-D).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace geomatch {

struct ConvexHull {
  int dim = 0;
  // Per facet: outward unit normal n and offset b, with n.x + b = 0 on the facet and
  // n.x + b <= 0 inside.
  std::vector<Eigen::VectorXd> normals;
  std::vector<double> offsets;
  // Per facet: `dim` row indices of the input points (a simplex: the output is triangulated),
  // in no particular orientation.
  std::vector<std::vector<int>> facets;
  std::vector<int> vertices;  // the input rows that are hull vertices
  double volume = 0;
  bool ok = false;
  std::string message;  // qhull's first message line when it failed
};

// The hull of the rows of `points` (points x dim). A flat or degenerate set returns ok = false
// with qhull's message, not an exception; throws geomatch::Error for non-finite coordinates or a
// dimension outside 2..8.
ConvexHull ComputeConvexHull(const Eigen::MatrixXd& points);

}  // namespace geomatch
