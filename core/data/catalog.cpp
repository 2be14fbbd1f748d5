#include "core/data/catalog.h"

#include <algorithm>

#include "core/common/data_paths.h"
#include "core/common/error.h"
#include "core/common/json_io.h"

namespace geomatch {
namespace fs = std::filesystem;

namespace {

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

// Paths in urdf_assets_meta.json start with "data/", the folder the data set was unpacked as.
fs::path DataRelative(const fs::path& root, const std::string& rel) {
  fs::path direct = root / rel;
  if (fs::exists(direct)) return direct;
  fs::path stripped;
  bool first = true;
  for (const auto& part : fs::path(rel)) {
    if (first) {
      first = false;
      continue;
    }
    stripped /= part;
  }
  return root / stripped;
}

struct DataHand {
  fs::path urdf;
  fs::path meshes;
};

std::vector<std::pair<std::string, DataHand>> DataHands(const DataRoot& data) {
  std::vector<std::pair<std::string, DataHand>> out;
  if (!data) return out;
  const fs::path meta_path = *data / "urdf" / "urdf_assets_meta.json";
  if (!fs::exists(meta_path)) return out;
  const nlohmann::json meta = ReadJsonFile(meta_path);
  if (!meta.contains("urdf_path") || !meta["urdf_path"].is_object()) {
    ThrowFileError(meta_path, "has no \"urdf_path\" object");
  }
  for (const auto& [name, rel] : meta["urdf_path"].items()) {
    if (!rel.is_string()) ThrowFileError(meta_path, "urdf_path." + name + " is not a string");
    DataHand hand{DataRelative(*data, rel.get<std::string>()), {}};
    if (meta.contains("meshes_path") && meta["meshes_path"].contains(name)) {
      hand.meshes = DataRelative(*data, meta["meshes_path"][name].get<std::string>());
    }
    // The meta file also names hands that the data set does not include.
    if (fs::exists(hand.urdf)) out.emplace_back(name, hand);
  }
  return out;
}

}  // namespace

std::vector<std::string> KnownHands(const DataRoot& data) {
  std::vector<std::string> names;
  const fs::path dir = AssetsDir() / "hands";
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string n = entry.path().filename().string();
      if (fs::exists(entry.path() / (n + ".urdf"))) names.push_back(n);
    }
  }
  std::sort(names.begin(), names.end());
  for (const auto& [name, hand] : DataHands(data)) names.push_back(name);
  return names;
}

HandSource ResolveHand(const std::string& name_or_urdf, const DataRoot& data) {
  const fs::path as_path(name_or_urdf);
  if (IsUrdfPath(name_or_urdf)) {
    if (!fs::is_regular_file(as_path)) ThrowFileError(as_path, "URDF not found");
    const std::string name = as_path.stem().string();
    return {name, as_path, {}, FindHandProfile(name, as_path)};
  }
  const fs::path builtin = AssetsDir() / "hands" / name_or_urdf / (name_or_urdf + ".urdf");
  if (fs::is_regular_file(builtin))
    return {name_or_urdf, builtin, {}, FindHandProfile(name_or_urdf, builtin)};
  for (const auto& [name, hand] : DataHands(data)) {
    if (name != name_or_urdf) continue;
    std::vector<fs::path> roots;
    if (!hand.meshes.empty()) roots.push_back(hand.meshes);
    HandProfile profile = FindHandProfile(name, hand.urdf);
    // The data set's poses hold every movable joint, mimic joints included (MultiDex layout).
    if (profile.mimic == HandProfile::Mimic::kDefault) profile.mimic = HandProfile::Mimic::kIndependent;
    return {name, hand.urdf, roots, profile};
  }
  std::string hint = data ? "" : " (set GEOMATCH_DATA or --data for the data-set hands)";
  throw Error("unknown hand '" + name_or_urdf + "' (known: " + Join(KnownHands(data)) + ")" + hint);
}

HandModel LoadHand(const std::string& name_or_urdf, const DataRoot& data) {
  const HandSource source = ResolveHand(name_or_urdf, data);
  HandModel hand = HandModel::Load(source.urdf, source.name, source.profile, source.mesh_roots);
  if (IsUrdfPath(name_or_urdf)) hand.set_ref(fs::absolute(source.urdf).lexically_normal().string());
  return hand;
}

std::optional<fs::path> DefaultKeypointFile(const HandModel& hand) {
  const HandProfile& profile = hand.profile();
  if (!profile.keypoints.empty() && !profile.source.empty()) {
    const fs::path p = profile.source.parent_path() / profile.keypoints;
    if (fs::exists(p)) return p;
  }
  const fs::path p = AssetsDir() / "keypoints" / (hand.name() + ".json");
  if (fs::exists(p)) return p;
  return std::nullopt;
}

fs::path KeypointFileFor(const HandModel& hand, const std::string& given) {
  if (!given.empty()) return given;
  if (auto file = DefaultKeypointFile(hand)) return *file;
  throw Error("hand '" + hand.name() + "' has no keypoint file: annotate one in the inspector and pass --keypoints");
}

std::vector<std::string> KnownObjects(const DataRoot& data) {
  std::vector<std::string> names;
  const fs::path dir = AssetsDir() / "objects";
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() == ".obj") names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  if (data && fs::is_directory(*data / "object")) {
    std::vector<std::string> found;
    for (const auto& set : fs::directory_iterator(*data / "object")) {
      if (!set.is_directory()) continue;
      for (const auto& obj : fs::directory_iterator(set.path())) {
        const std::string n = obj.path().filename().string();
        if (fs::exists(obj.path() / (n + ".stl"))) {
          found.push_back(set.path().filename().string() + "+" + n);
        }
      }
    }
    std::sort(found.begin(), found.end());
    names.insert(names.end(), found.begin(), found.end());
  }
  return names;
}

fs::path ResolveObject(const std::string& name_or_mesh, const DataRoot& data) {
  const fs::path as_path(name_or_mesh);
  if (as_path.has_extension() || name_or_mesh.find('/') != std::string::npos) {
    if (!fs::is_regular_file(as_path)) ThrowFileError(as_path, "mesh file not found");
    return as_path;
  }
  const fs::path builtin = AssetsDir() / "objects" / (name_or_mesh + ".obj");
  if (fs::is_regular_file(builtin)) return builtin;
  if (const size_t plus = name_or_mesh.find('+'); data && plus != std::string::npos) {
    const std::string set = name_or_mesh.substr(0, plus);
    const std::string name = name_or_mesh.substr(plus + 1);
    const fs::path mesh = *data / "object" / set / name / (name + ".stl");
    if (fs::is_regular_file(mesh)) return mesh;
  }
  std::vector<std::string> known = KnownObjects(data);
  if (known.size() > 12) {
    const size_t more = known.size() - 12;
    known.resize(12);
    known.push_back("... " + std::to_string(more) + " more; see 'geomatch objects'");
  }
  throw Error("unknown object '" + name_or_mesh + "' (known: " + Join(known) + ")");
}

}  // namespace geomatch
