#include "core/data/dataset_from_grasps.h"
#include "core/hand/kinematics.h"

#include <set>
#include <sstream>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace geomatch {

namespace fs = std::filesystem;

std::map<std::string, FromGraspsCount> WriteDatasetFromGrasps(const GraspDataset& like,
                                                              const std::vector<GraspEntry>& grasps,
                                                              const std::vector<GraspKeys>& keys,
                                                              const std::vector<GraspVerdicts>& verdicts,
                                                              const std::string& grasps_file,
                                                              const nlohmann::json& provenance, const fs::path& out) {
  const Manifest& from = like.manifest();
  if (grasps.empty()) ThrowFileError(grasps_file, "holds no grasps");
  if (keys.size() != grasps.size()) throw Error("WriteDatasetFromGrasps: one hand and object name per grasp");
  if (verdicts.empty()) throw Error("a data set from grasps needs at least one physics test's verdicts");
  Manifest manifest;
  nlohmann::json protocols = nlohmann::json::array();
  for (const GraspVerdicts& v : verdicts) {
    if (v.held.size() != grasps.size()) {
      ThrowFileError(grasps_file, "has " + std::to_string(grasps.size()) + " grasps, the " + v.protocol + " verdicts " +
                                      std::to_string(v.held.size()));
    }
    protocols.push_back(v.protocol);
  }
  manifest.generator = {{"method", "from-grasps"}, {"like", from.id}, {"held_under", protocols}, {"grasps", provenance}};
  std::map<std::string, FromGraspsCount> counts;
  std::map<std::string, std::ostringstream> lines;
  std::map<std::pair<std::string, std::string>, int> attempt;
  for (size_t i = 0; i < grasps.size(); ++i) {
    const std::string where = "grasp " + std::to_string(i) + ": ";
    const auto hand = from.hands.find(keys[i].hand);
    if (hand == from.hands.end()) {
      ThrowFileError(grasps_file, where + "hand '" + keys[i].hand + "' is not in the data set " + like.dir().string());
    }
    if (!from.objects.count(keys[i].object)) {
      ThrowFileError(grasps_file, where + "object '" + keys[i].object + "' is not in the data set " + like.dir().string());
    }
    if (grasps[i].q.size() != kPoseJoints + hand->second.dof) {
      ThrowFileError(grasps_file, where + "pose has " + std::to_string(grasps[i].q.size()) + " values, hand '" +
                                      keys[i].hand + "' needs " + std::to_string(kPoseJoints + hand->second.dof));
    }
    manifest.hands[keys[i].hand] = hand->second;
    manifest.objects[keys[i].object] = from.objects.at(keys[i].object);
    GraspRecord r;
    r.hand = keys[i].hand;
    r.object = keys[i].object;
    r.attempt = attempt[{r.hand, r.object}]++;
    r.q = grasps[i].q;
    r.kept = true;
    nlohmann::json held = nlohmann::json::object();
    for (const GraspVerdicts& v : verdicts) {
      held[v.protocol] = static_cast<bool>(v.held[i]);
      if (!v.held[i] && r.kept) {
        r.kept = false;
        r.rejection = "did not hold under the " + v.protocol + " test";
      }
    }
    r.metrics = {{"from_grasps", i}, {"held", held}};
    if (grasps[i].method) r.metrics["method"] = *grasps[i].method;
    lines[r.hand] << ToJson(r).dump() << "\n";
    FromGraspsCount& c = counts[r.hand];
    c.kept += r.kept;
    ++c.grasps;
  }
  // A URDF hand's path is relative to the data-set folder: rebase it from `like` onto `out`.
  for (auto& [name, hand] : manifest.hands) {
    if (hand.source.empty() || fs::path(hand.source).is_absolute()) continue;
    const fs::path urdf = fs::absolute(like.dir() / hand.source).lexically_normal();
    hand.source = urdf.lexically_relative(fs::absolute(out).lexically_normal()).string();
  }
  CreateDatasetFolder(out, [&](const fs::path& dir) {
    for (auto& [name, object] : manifest.objects) {
      const fs::path cloud = CloudFile(dir, name);
      fs::create_directories(cloud.parent_path());
      fs::copy_file(like.dir() / object.cloud, cloud);
      object.cloud = fs::relative(cloud, dir).string();
    }
    UpdateManifest(dir, manifest);
    for (const auto& [hand, text] : lines) WriteTextAtomically(DatasetGraspsPath(dir, hand), text.str());
  });
  return counts;
}

}  // namespace geomatch
