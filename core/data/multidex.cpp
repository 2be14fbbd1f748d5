#include "core/data/multidex.h"
#include "core/hand/kinematics.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/normal_estimation.h"
#include "core/geometry/point_cloud_io.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/keypoints.h"

namespace geomatch {
namespace fs = std::filesystem;

namespace {

// The cloud's normals from its mesh, if `root` has a mesh of that name and the cloud lies on it
// (median distance under 2 mm: some MultiDex objects were re-centred after sampling).
bool MeshNormals(const std::string& object, const Points& points, const DataRoot& root, Points* normals) {
  fs::path mesh_file;
  try {
    mesh_file = ResolveObject(object, root);
  } catch (const Error&) {
    return false;
  }
  const SurfaceDistance surface(LoadMesh(mesh_file));
  std::vector<double> distance(points.rows());
  normals->resize(points.rows(), 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    Eigen::Vector3d closest, normal;
    surface.Closest(points.row(i).transpose(), &closest, &normal);
    distance[i] = (closest - points.row(i).transpose()).norm();
    normals->row(i) = normal.transpose();
  }
  std::nth_element(distance.begin(), distance.begin() + distance.size() / 2, distance.end());
  return distance[distance.size() / 2] < 0.002;
}

bool GoodObjectName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

void FillFolder(const MultiDexSet& set, const std::string& source, const std::string& source_hash,
                const DataRoot& root, const fs::path& dir, ImportReport* report) {
  // Hands first: every robot must load and every q must fit it, before anything is written.
  std::map<std::string, HandModel> hands;
  Manifest manifest;
  manifest.generator = {{"method", "multidex-import"}, {"source", fs::path(source).filename().string()},
                        {"source_hash", source_hash}};
  for (size_t k = 0; k < set.grasps.size(); ++k) {
    const MultiDexGrasp& g = set.grasps[k];
    const std::string where = source + ": metadata[" + std::to_string(k) + "]";
    if (!hands.count(g.robot)) {
      try {
        hands.emplace(g.robot, LoadHand(g.robot, root));
      } catch (const Error& e) {
        throw Error(where + ": robot '" + g.robot + "': " + e.what());
      }
      const HandModel& hand = hands.at(g.robot);
      const auto keypoint_file = DefaultKeypointFile(hand);
      if (!keypoint_file) {
        throw Error(where + ": hand '" + g.robot + "' has no keypoint file (annotate one in the inspector first)");
      }
      LoadKeypoints(*keypoint_file, hand);  // validates them against the hand
      ManifestHand mh;
      mh.dof = hand.NumDof();
      for (int d = 0; d < hand.NumDof(); ++d) mh.joints.push_back(hand.joints()[hand.DofJoint(d)].name);
      mh.keypoints = ReadJsonFile(*keypoint_file);
      mh.keypoints_hash = HashText(mh.keypoints.dump());
      manifest.hands[g.robot] = mh;
    }
    const int need = kPoseJoints + hands.at(g.robot).NumDof();
    if (g.q.size() != need) {
      throw Error(where + ": q has " + std::to_string(g.q.size()) + " values, hand '" + g.robot + "' needs " +
                  std::to_string(need) + " (translation 3 + rotation 6 + joints)");
    }
    if (!g.q.allFinite()) throw Error(where + ": q has non-finite values");
    if (!set.clouds.count(g.object)) throw Error(where + ": object '" + g.object + "' has no point cloud");
  }
  if (set.grasps.empty()) throw Error(source + ": holds no grasps");

  // Objects used by the grasps, with normals.
  std::set<std::string> used;
  for (const MultiDexGrasp& g : set.grasps) used.insert(g.object);
  for (const std::string& name : used) {
    if (!GoodObjectName(name)) throw Error(source + ": object name '" + name + "' cannot be a file name");
    PointCloud cloud;
    cloud.points = set.clouds.at(name);
    if (cloud.points.rows() < 16 || !cloud.points.allFinite()) {
      throw Error(source + ": object '" + name + "' has " + std::to_string(cloud.points.rows()) +
                  " points or non-finite values (needs 16 or more, finite)");
    }
    if (MeshNormals(name, cloud.points, root, &cloud.normals)) {
      ++report->mesh_normals;
    } else {
      cloud.normals = EstimateNormals(cloud.points);
      ++report->estimated_normals;
    }
    const fs::path file = CloudFile(dir, name);
    fs::create_directories(file.parent_path());
    WritePointCloud(file, cloud);
    manifest.objects[name] = {fs::relative(file, dir).string(), cloud.Size(), name};
  }
  report->objects = static_cast<int>(used.size());

  // One grasps file per hand; attempts numbered per (hand, object) in file order.
  std::map<std::string, std::ostringstream> lines;
  std::map<std::pair<std::string, std::string>, int> attempt;
  for (size_t k = 0; k < set.grasps.size(); ++k) {
    const MultiDexGrasp& g = set.grasps[k];
    GraspRecord r;
    r.hand = g.robot;
    r.object = g.object;
    r.attempt = attempt[{g.robot, g.object}]++;
    r.kept = true;
    r.q = g.q;
    r.metrics = {{"imported_from", fs::path(source).filename().string()}, {"index", k}};
    lines[g.robot] << ToJson(r).dump() << "\n";
    ++report->grasps_per_hand[g.robot];
  }
  UpdateManifest(dir, manifest);
  for (const auto& [hand, text] : lines) {
    const fs::path file = DatasetGraspsPath(dir, hand);
    fs::create_directories(file.parent_path());
    WriteTextAtomically(file, text.str());
  }
}

}  // namespace

ImportReport ImportMultiDex(const MultiDexSet& set, const std::string& source, const std::string& source_hash,
                            const DataRoot& root, const fs::path& out) {
  if (fs::exists(out)) ThrowFileError(out, "already exists; import into a new folder");
  ImportReport report;
  CreateDatasetFolder(out, [&](const fs::path& staging) { FillFolder(set, source, source_hash, root, staging, &report); });
  return report;
}

MultiDexSet ExportMultiDex(const GraspDataset& dataset, const std::vector<std::string>& hands) {
  for (const std::string& h : hands) {
    if (!dataset.manifest().hands.count(h)) throw Error("data set " + dataset.dir().string() + " has no hand '" + h + "'");
  }
  MultiDexSet set;
  for (const GraspRecord& r : dataset.records()) {
    if (!r.kept || (!hands.empty() && std::find(hands.begin(), hands.end(), r.hand) == hands.end())) continue;
    set.grasps.push_back({r.q, r.object, r.hand});
    if (!set.clouds.count(r.object)) set.clouds[r.object] = dataset.Cloud(r.object).points;
  }
  if (set.grasps.empty()) throw Error("data set " + dataset.dir().string() + " has no kept grasps to export");
  return set;
}

}  // namespace geomatch
