#include "core/geometry/knn_graph.h"

#include <vector>

#include "core/common/error.h"
#include "core/geometry/kd_tree.h"

namespace geomatch {

SparseGraph BuildKnnGraph(const Points& points, int k) {
  const int n = static_cast<int>(points.rows());
  if (k < 1 || n < k + 1) {
    throw Error("k-NN graph: need at least " + std::to_string(k + 1) + " points, got " +
                std::to_string(n));
  }
  if (!points.allFinite()) throw Error("k-NN graph: point cloud has non-finite coordinates");
  const KdTree tree(points);
  std::vector<Eigen::Triplet<float, int>> entries;
  entries.reserve(static_cast<size_t>(n) * (2 * k + 1));
  for (int i = 0; i < n; ++i) {
    // Ask for one extra so the point itself can be dropped even among duplicates.
    const std::vector<int> nn = tree.Nearest(points.row(i).transpose(), k + 1);
    int added = 0;
    for (int j : nn) {
      if (j == i || added == k) continue;
      entries.emplace_back(i, j, 1.0f);
      entries.emplace_back(j, i, 1.0f);
      ++added;
    }
    entries.emplace_back(i, i, 1.0f);
  }
  SparseGraph graph(n, n);
  // Duplicates (an edge found from both ends) must collapse to 1: max(A, A^T), not A + A^T.
  graph.setFromTriplets(entries.begin(), entries.end(), [](float a, float) { return a; });
  for (int i = 0; i < n; ++i) {
    float degree = 0;
    for (SparseGraph::InnerIterator it(graph, i); it; ++it) degree += it.value();
    for (SparseGraph::InnerIterator it(graph, i); it; ++it) it.valueRef() /= degree;
  }
  return graph;
}

}  // namespace geomatch
