#pragma once
// The network's inputs (docs/PROTOCOL.md, "Inputs and point clouds"): a hand's rest cloud, graph
// and keypoint vertices; an object's cloud and graph; sparse block-diagonal batches of graphs.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/hand/hand_model.h"
#include "core/hand/keypoints.h"
#include "core/model/geomatch_net.h"

namespace geomatch {

// A hand as the network sees it: its rest cloud, graph and keypoint vertices.
struct NetHand {
  std::string name;
  std::string keypoints_hash;
  torch::Tensor x;                           // [M, 3] rest cloud, hand base frame
  std::vector<int64_t> row_ptr, cols;        // CSR graph
  std::vector<float> values;
  std::array<int64_t, kNumKeypoints> keypoint_vertex{};
};
struct NetObject {
  std::string name;
  torch::Tensor x;                           // [N, 3]
  Points points, normals;                    // the same points (and normals), for labels and IK
  std::vector<int64_t> row_ptr, cols;
  std::vector<float> values;
};
// Block-diagonal sparse adjacency of graphs (NetHand or NetObject) of n vertices each.
template <typename Graph>
torch::Tensor BlockDiagonal(const std::vector<const Graph*>& graphs, int64_t n) {
  std::vector<int64_t> row_ptr = {0}, cols;
  std::vector<float> values;
  int64_t offset = 0;
  for (const Graph* g : graphs) {
    for (int64_t r = 0; r < n; ++r) {
      for (int64_t k = g->row_ptr[r]; k < g->row_ptr[r + 1]; ++k) {
        cols.push_back(g->cols[k] + offset);
        values.push_back(g->values[k]);
      }
      row_ptr.push_back(static_cast<int64_t>(cols.size()));
    }
    offset += n;
  }
  return SparseFromCsr(row_ptr, cols, values, offset);
}

// Builds a hand's network input: the first config.hand_points of its cloud at rest (the
// project's hand-cloud seed), its graph and the vertex nearest to each keypoint.
NetHand MakeNetHand(const HandModel& hand, const KeypointSet& keypoints, const std::string& keypoints_hash,
                    const ModelConfig& config);
// An object's network input from its cloud (the first config.object_points points).
NetObject MakeNetObject(const std::string& name, const PointCloud& cloud, const ModelConfig& config);

// Points as a float [N, 3] tensor.
torch::Tensor ToTensor(const Points& p);

}  // namespace geomatch
