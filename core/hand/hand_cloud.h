#pragma once
// The hand's surface point cloud (docs/PROTOCOL.md, "Inputs and point clouds": 1000 points, area-weighted over all visual meshes
// at the rest pose). Each point is stored in its link's frame so it follows the joints.
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/hand/hand_model.h"

namespace geomatch {

constexpr int kHandCloudSize = 1000;
// The seed of the hand cloud the network, the annotations and the inspector share.
constexpr uint64_t kHandCloudSeed = 0;

struct HandCloud {
  std::vector<int> link;  // link index per point
  Points p_link;          // N x 3, metres, in that link's frame
  Points n_link;          // N x 3 unit normals, link frame
  int Size() const { return static_cast<int>(link.size()); }
};

// Samples `count` points on the visual meshes placed at pose q (the rest pose by default),
// with probability proportional to area. Throws if the hand has no visual geometry.
HandCloud SampleHandCloud(const HandModel& hand, const Eigen::VectorXd& q, int count,
                          uint64_t seed);

// The cloud in world coordinates at the given link transforms.
PointCloud HandCloudInWorld(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T_world_links);

// All visual meshes of the hand merged in world coordinates; `face_link`, if given, receives
// the link index of each face.
TriMesh HandMeshInWorld(const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links,
                        std::vector<int>* face_link = nullptr);

}  // namespace geomatch
