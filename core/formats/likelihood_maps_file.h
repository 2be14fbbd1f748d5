#pragma once
// The likelihood-maps file of `geomatch predict --maps`, which the inspector's predictions panel
// and the demo's heatmaps read. One reader and one writer, here.
//
//   {"hand": "<name>", "object": "<name>",
//    "points": [[x, y, z] x N],                  the object cloud the network saw (object frame, m)
//    "likelihood": [[p x N] x 6],                sigmoid(P_F) per keypoint
//    "grasps": [{"rank": k, "vertices": [v x 6], "marginals": [[p x N] x 5], "q": [...]}, ...]}
// Each grasp's marginals are the AR modules M_1..M_5 at that grasp's steps (docs/PROTOCOL.md,
// "Inference and decoding").
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/point_cloud.h"

namespace geomatch {

struct MapsGrasp {
  int rank = 0;                          // of keypoint 0's vertex by P_F(., 0)
  std::array<int, 6> vertex{};           // chosen cloud vertex per keypoint
  std::vector<std::vector<float>> marginals;  // 5 x N
  std::vector<double> q;                 // the grasp's pose (MultiDex layout)
};

struct LikelihoodMaps {
  std::string hand, object;
  Points points;                                 // N x 3
  std::vector<std::vector<float>> likelihood;    // 6 x N
  std::vector<MapsGrasp> grasps;
};

// Throws geomatch::Error naming the file: not such a file, 6 maps of one value per point, 5
// marginals per grasp, vertices inside the cloud, finite values.
LikelihoodMaps ReadLikelihoodMaps(const std::filesystem::path& path);
// Validates as the reader does, then writes on one line (the maps are large), atomically.
void WriteLikelihoodMaps(const std::filesystem::path& path, const LikelihoodMaps& maps);

}  // namespace geomatch
