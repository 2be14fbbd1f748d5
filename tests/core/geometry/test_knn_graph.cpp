#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/common/error.h"
#include "core/geometry/knn_graph.h"
#include "core/geometry/primitives.h"
#include "core/geometry/surface_sampler.h"

namespace geomatch {
namespace {

std::vector<int> BruteForceKnn(const Points& p, int i, int k) {
  std::vector<int> idx;
  for (int j = 0; j < p.rows(); ++j) {
    if (j != i) idx.push_back(j);
  }
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return (p.row(a) - p.row(i)).squaredNorm() < (p.row(b) - p.row(i)).squaredNorm();
  });
  idx.resize(k);
  return idx;
}

TEST(KnnGraph, MatchesTheProtocolDefinition) {
  const Points p = SampleSurface(MakeTorus(0.04, 0.012), 600, 5).cloud.points;
  const SparseGraph g = BuildKnnGraph(p, 8);
  const Eigen::MatrixXf dense = Eigen::MatrixXf(g);
  for (int i = 0; i < p.rows(); ++i) {
    // Row-normalised: D^-1 (A + I) rows sum to one, every entry of a row is 1/degree.
    EXPECT_NEAR(dense.row(i).sum(), 1.0f, 1e-5);
    const float w = dense(i, i);
    EXPECT_GT(w, 0) << "self-loop missing at " << i;
    int degree = 0;
    for (int j = 0; j < p.rows(); ++j) {
      if (dense(i, j) != 0) {
        ++degree;
        EXPECT_FLOAT_EQ(dense(i, j), w);
        EXPECT_NE(dense(j, i), 0) << "not symmetric at " << i << "," << j;
      }
    }
    EXPECT_GE(degree, 9);  // 8 neighbours + itself, more where others chose i
    for (int j : BruteForceKnn(p, i, 8)) EXPECT_NE(dense(i, j), 0) << i << " misses " << j;
  }
}

TEST(KnnGraph, DuplicatePointsStillGetEightNeighbours) {
  Points p(20, 3);
  p.setZero();  // all points identical
  const SparseGraph g = BuildKnnGraph(p, 8);
  for (int i = 0; i < 20; ++i) EXPECT_GE(g.row(i).nonZeros(), 9);
}

TEST(KnnGraph, RejectsTooFewOrNonFinitePoints) {
  Points few(5, 3);
  few.setRandom();
  EXPECT_THROW(BuildKnnGraph(few, 8), Error);
  Points nan(20, 3);
  nan.setRandom();
  nan(3, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(BuildKnnGraph(nan, 8), Error);
}

}  // namespace
}  // namespace geomatch
