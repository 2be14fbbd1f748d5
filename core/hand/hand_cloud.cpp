#include "core/hand/hand_cloud.h"

#include "core/common/error.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"

namespace geomatch {

TriMesh HandMeshInWorld(const HandModel& hand, const std::vector<Eigen::Isometry3d>& T_world_links,
                        std::vector<int>* face_link) {
  TriMesh merged;
  if (face_link) face_link->clear();
  for (size_t l = 0; l < hand.links().size(); ++l) {
    for (const Visual& visual : hand.links()[l].visuals) {
      Append(merged, Transformed(visual.mesh, T_world_links[l] * visual.T_link_visual));
      if (face_link) face_link->insert(face_link->end(), visual.mesh.NumFaces(), static_cast<int>(l));
    }
  }
  return merged;
}

HandCloud SampleHandCloud(const HandModel& hand, const Eigen::VectorXd& q, int count,
                          uint64_t seed) {
  const std::vector<Eigen::Isometry3d> T = LinkTransforms(hand, q);
  std::vector<int> face_link;
  const TriMesh mesh = HandMeshInWorld(hand, T, &face_link);
  if (mesh.Empty()) throw Error("hand '" + hand.name() + "' has no visual geometry to sample");
  const SurfaceSample sample = SampleSurface(mesh, count, seed);
  HandCloud cloud;
  cloud.link.resize(count);
  cloud.p_link.resize(count, 3);
  cloud.n_link.resize(count, 3);
  for (int i = 0; i < count; ++i) {
    const int l = face_link[sample.faces[i]];
    cloud.link[i] = l;
    cloud.p_link.row(i) = (T[l].inverse() * sample.cloud.points.row(i).transpose()).transpose();
    cloud.n_link.row(i) = (T[l].linear().transpose() * sample.cloud.normals.row(i).transpose()).transpose();
  }
  return cloud;
}

PointCloud HandCloudInWorld(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T_world_links) {
  PointCloud out;
  out.points.resize(cloud.Size(), 3);
  out.normals.resize(cloud.Size(), 3);
  for (int i = 0; i < cloud.Size(); ++i) {
    const Eigen::Isometry3d& T = T_world_links[cloud.link[i]];
    out.points.row(i) = (T * cloud.p_link.row(i).transpose()).transpose();
    out.normals.row(i) = (T.linear() * cloud.n_link.row(i).transpose()).transpose();
  }
  return out;
}

}  // namespace geomatch
