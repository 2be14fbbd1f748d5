// Convex pieces of an object for MuJoCo: a convex mesh is one piece, a torus is several that
// cover it closely, the measures agree with volumes known in closed form, and the cache gives the
// same pieces back (and survives a damaged file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/geometry/primitives.h"
#include "core/sim/convex_decomposition.h"
#include "core/sim/sim_assets.h"
#include "tests/test_util.h"

namespace geomatch {
namespace {

TEST(ConvexDecomposition, AConvexMeshIsOnePieceOfItsOwnVolume) {
  const TriMesh box = MakeBox(Eigen::Vector3d(0.05, 0.04, 0.08));
  const ConvexDecomposition d = DecomposeMesh(box);
  ASSERT_EQ(d.pieces.size(), 1u);
  EXPECT_NEAR(d.quality.mesh_volume, 0.05 * 0.04 * 0.08, 0.05 * 0.05 * 0.04 * 0.08);  // Monte Carlo, 20000 samples
  EXPECT_NEAR(d.quality.pieces_volume, d.quality.mesh_volume, 1e-12);
  EXPECT_EQ(d.quality.missing_volume, 0);
  EXPECT_NEAR(d.pieces[0].volume, 0.05 * 0.04 * 0.08, 1e-12);  // qhull's, exact
  EXPECT_LT(d.quality.pieces_to_mesh, 2e-4);
  EXPECT_LT(d.quality.mesh_to_pieces, 1e-3);
}

TEST(ConvexDecomposition, ATorusIsSeveralPiecesThatCoverIt) {
  const double R = 0.05, r = 0.015;
  const TriMesh torus = MakeTorus(R, r);
  const ConvexDecomposition d = DecomposeMesh(torus);
  EXPECT_GT(d.pieces.size(), 3u);  // its hull would fill the hole
  const double volume = 2 * M_PI * M_PI * R * r * r;
  EXPECT_NEAR(d.quality.mesh_volume, volume, 0.1 * volume);
  // The pieces stand for the torus within a few millimetres and a tenth of its volume.
  EXPECT_LT(d.quality.missing_volume + d.quality.extra_volume, 0.15 * volume);
  EXPECT_LT(d.quality.pieces_to_mesh, 0.006);
  EXPECT_LT(d.quality.mesh_to_pieces, 0.006);
  // No piece fills the hole: the torus's centre is outside every one (n.0 + d > 0 for a plane).
  for (const ConvexPiece& p : d.pieces) {
    bool inside = true;
    for (const Eigen::Vector4d& h : p.planes) inside = inside && h[3] <= 0;
    EXPECT_FALSE(inside);
  }
}

TEST(ConvexDecomposition, TheCacheGivesTheSamePiecesAndADamagedOneIsMadeAgain) {
  testing::TempDir dir;
  ::setenv("GEOMATCH_CACHE", dir.path().c_str(), 1);
  const SimObject a = MakeSimObject("torus", MakeTorus(0.05, 0.015));
  const ConvexDecomposition& made = ObjectPieces(a);
  EXPECT_FALSE(made.from_cache);
  EXPECT_EQ(&ObjectPieces(a), &made);  // once per object
  const SimObject b = MakeSimObject("torus", MakeTorus(0.05, 0.015));
  const ConvexDecomposition& cached = ObjectPieces(b);
  EXPECT_TRUE(cached.from_cache);
  ASSERT_EQ(cached.pieces.size(), made.pieces.size());
  for (size_t k = 0; k < made.pieces.size(); ++k) {
    EXPECT_EQ(cached.pieces[k].vertices.rows(), made.pieces[k].vertices.rows());
    EXPECT_TRUE(cached.pieces[k].vertices.isApprox(made.pieces[k].vertices, 1e-12));
  }
  for (const auto& f : std::filesystem::directory_iterator(dir.path() / "convex")) std::ofstream(f.path()) << "{";
  const SimObject c = MakeSimObject("torus", MakeTorus(0.05, 0.015));
  EXPECT_FALSE(ObjectPieces(c).from_cache);
  EXPECT_EQ(ObjectPieces(c).pieces.size(), made.pieces.size());
  ::unsetenv("GEOMATCH_CACHE");
}

}  // namespace
}  // namespace geomatch
