#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/geometry/primitives.h"
#include "core/geometry/sdf_grid.h"

namespace geomatch {
namespace {

TEST(SdfGrid, InterpolatesTheBoxDistanceAndItsGradient) {
  const Eigen::Vector3d half(0.03, 0.02, 0.01);
  const TriMesh box = MakeBox(2 * half);
  const SurfaceDistance exact(box);
  const SdfGrid grid(box, exact, 0.002, 0.02);
  Rng rng(7);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(0.1 * (rng.Uniform() - 0.5), 0.08 * (rng.Uniform() - 0.5), 0.06 * (rng.Uniform() - 0.5));
    const Eigen::Vector3d q = p.cwiseAbs() - half;
    const double truth = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    if (std::abs(truth) < 0.003) continue;  // edges and corners blur within a cell
    Eigen::Vector3d g;
    EXPECT_NEAR(grid.Signed(p, &g), truth, 0.002) << p.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 1000);
  // In front of a face, the gradient is that face's normal.
  Eigen::Vector3d g;
  grid.Signed(Eigen::Vector3d(0.04, 0.001, 0.0), &g);
  EXPECT_GT(g.normalized().x(), 0.95);
  grid.Signed(Eigen::Vector3d(0.0, 0.0, -0.006), &g);  // inside, nearest face -z
  EXPECT_LT(g.normalized().z(), -0.9);
}

TEST(SdfGrid, FarPointsStillPointBackAtTheObject) {
  const TriMesh box = MakeBox(Eigen::Vector3d(0.02, 0.02, 0.02));
  const SurfaceDistance exact(box);
  const SdfGrid grid(box, exact, 0.003, 0.01);
  Eigen::Vector3d g;
  const double d = grid.Signed(Eigen::Vector3d(0.5, 0, 0), &g);
  EXPECT_NEAR(d, 0.49, 0.005);
  EXPECT_GT(g.x(), 0.99);
  EXPECT_GT(grid.Signed(Eigen::Vector3d(0.2, 0.2, 0)), grid.Signed(Eigen::Vector3d(0.1, 0.1, 0)));
}

// A node is computed when a query first needs it, and holds SurfaceDistance's value there, as
// when the whole grid was computed up front.
TEST(SdfGrid, ComputesTheNodesItIsAskedAboutWithSurfaceDistancesValues) {
  const TriMesh torus = MakeTorus(0.04, 0.012, 48, 24);
  const SurfaceDistance exact(torus);
  const SdfGrid grid(torus, exact, 0.003, 0.03);
  EXPECT_EQ(grid.computed_nodes(), 0);
  grid.Signed(Eigen::Vector3d(0.04, 0.001, 0.002));
  EXPECT_EQ(grid.computed_nodes(), 8);
  grid.Signed(Eigen::Vector3d(0.0401, 0.0011, 0.0021));  // the same cell
  EXPECT_EQ(grid.computed_nodes(), 8);
  long nodes = 0;
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      for (int x = 0; x < grid.size().x(); ++x, ++nodes) {
        const Eigen::Vector3d p = grid.origin() + grid.cell() * Eigen::Vector3d(x, y, z);
        ASSERT_NEAR(grid.Signed(p), exact.Signed(p), 1e-6) << p.transpose();  // float nodes
      }
    }
  }
  EXPECT_EQ(grid.computed_nodes(), nodes);
}

TEST(SdfGrid, RefusesAnEmptyMesh) {
  const TriMesh box = MakeBox(Eigen::Vector3d(0.02, 0.02, 0.02));
  const SurfaceDistance exact(box);
  EXPECT_THROW(SdfGrid(TriMesh{}, exact), Error);
}

}  // namespace
}  // namespace geomatch
