#include "core/model/net_inputs.h"

#include "core/common/error.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/knn_graph.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

void ToCsr(const SparseGraph& g, std::vector<int64_t>* row_ptr, std::vector<int64_t>* cols, std::vector<float>* values) {
  row_ptr->assign(1, 0);
  for (int r = 0; r < g.rows(); ++r) {
    for (SparseGraph::InnerIterator it(g, r); it; ++it) {
      cols->push_back(it.col());
      values->push_back(it.value());
    }
    row_ptr->push_back(static_cast<int64_t>(cols->size()));
  }
}

}  // namespace

torch::Tensor ToTensor(const Points& p) {
  torch::Tensor t = torch::empty({p.rows(), 3}, torch::kFloat32);
  auto a = t.accessor<float, 2>();
  for (int i = 0; i < p.rows(); ++i) {
    for (int k = 0; k < 3; ++k) a[i][k] = static_cast<float>(p(i, k));
  }
  return t;
}

NetHand MakeNetHand(const HandModel& hand, const KeypointSet& keypoints, const std::string& keypoints_hash,
                    const ModelConfig& config) {
  NetHand h;
  h.name = hand.name();
  h.keypoints_hash = keypoints_hash;
  const auto T = LinkTransforms(hand, RestPose(hand));
  const PointCloud cloud = HandCloudInWorld(SampleHandCloud(hand, RestPose(hand), config.hand_points, kHandCloudSeed), T);
  h.x = ToTensor(cloud.points);
  ToCsr(BuildKnnGraph(cloud.points), &h.row_ptr, &h.cols, &h.values);
  const KdTree tree(cloud.points);
  const auto points = KeypointPositions(hand, keypoints, T);
  for (int i = 0; i < kNumKeypoints; ++i) h.keypoint_vertex[i] = tree.NearestOne(points.row(i).transpose());
  return h;
}

NetObject MakeNetObject(const std::string& name, const PointCloud& cloud, const ModelConfig& config) {
  if (cloud.Size() < config.object_points) {
    throw Error("object '" + name + "' has " + std::to_string(cloud.Size()) + " cloud points, the model needs " +
                std::to_string(config.object_points));
  }
  NetObject o;
  o.name = name;
  o.points = cloud.points.topRows(config.object_points);
  o.normals = cloud.HasNormals() ? Points(cloud.normals.topRows(config.object_points)) : Points::Zero(config.object_points, 3);
  o.x = ToTensor(o.points);
  ToCsr(BuildKnnGraph(o.points), &o.row_ptr, &o.cols, &o.values);
  return o;
}

}  // namespace geomatch
