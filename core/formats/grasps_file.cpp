#include "core/formats/grasps_file.h"

#include <nlohmann/json.hpp>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/hand/hand_ref.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;
constexpr size_t kMinPoseSize = 9;  // translation 3 + rotation 6, then joints

// Reads entry fields with errors that name the file, the grasp and the key.
class EntryReader {
 public:
  EntryReader(const fs::path& path, const nlohmann::json& j, size_t i)
      : path_(path), j_(j), where_("grasp " + std::to_string(i)) {}

  [[noreturn]] void Fail(const std::string& what) const { ThrowFileError(path_, where_ + " " + what); }
  bool Has(const char* key) const { return j_.contains(key) && !j_[key].is_null(); }

  std::string String(const char* key) const {
    if (!j_.contains(key) || !j_[key].is_string()) Fail(std::string("needs a \"") + key + "\" name");
    return j_[key].get<std::string>();
  }
  std::optional<std::string> OptString(const char* key) const {
    if (!Has(key)) return std::nullopt;
    if (!j_[key].is_string()) Fail(std::string("has a \"") + key + "\" that is not a string");
    return j_[key].get<std::string>();
  }
  std::optional<int> OptInt(const char* key) const {
    if (!Has(key)) return std::nullopt;
    if (!j_[key].is_number_integer()) Fail(std::string("has a \"") + key + "\" that is not an integer");
    return JsonInteger<int>(j_[key]);
  }
  std::optional<double> OptNumber(const char* key) const {
    if (!Has(key)) return std::nullopt;
    return Number(j_[key], key);
  }
  double Number(const nlohmann::json& v, const std::string& what) const {
    if (!v.is_number()) Fail("has a \"" + what + "\" that is not a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail("has a non-finite \"" + what + "\"");
    return x;
  }
  // A list of exactly kGraspKeypoints values read by `read` (value, name of the element).
  template <class T, class F>
  std::optional<std::array<T, kGraspKeypoints>> OptList(const char* key, F read) const {
    if (!Has(key)) return std::nullopt;
    const nlohmann::json& a = j_[key];
    if (!a.is_array() || a.size() != kGraspKeypoints) {
      Fail(std::string("needs \"") + key + "\" to list " + std::to_string(kGraspKeypoints) + " values");
    }
    std::array<T, kGraspKeypoints> out{};
    for (int k = 0; k < kGraspKeypoints; ++k) out[k] = read(a[k], std::string(key) + "[" + std::to_string(k) + "]");
    return out;
  }
  std::optional<KeypointRows> OptRows(const char* key) const {
    const auto rows = OptList<Eigen::Vector3d>(key, [&](const nlohmann::json& r, const std::string& name) {
      if (!r.is_array() || r.size() != 3) Fail("needs " + name + " as [x, y, z]");
      return Eigen::Vector3d(Number(r[0], name), Number(r[1], name), Number(r[2], name));
    });
    if (!rows) return std::nullopt;
    KeypointRows m;
    for (int k = 0; k < kGraspKeypoints; ++k) m.row(k) = (*rows)[k].transpose();
    return m;
  }
  Eigen::VectorXd Pose() const {
    if (!j_.contains("q") || !j_["q"].is_array() || j_["q"].size() < kMinPoseSize) {
      Fail("needs a \"q\" array of at least 9 numbers");
    }
    const nlohmann::json& q = j_["q"];
    Eigen::VectorXd out(q.size());
    for (size_t k = 0; k < q.size(); ++k) {
      if (!q[k].is_number()) Fail(": q[" + std::to_string(k) + "] is not a number");
      out[k] = q[k].get<double>();
    }
    if (!out.allFinite()) Fail("has non-finite values in q");
    return out;
  }
  const nlohmann::json& json() const { return j_; }

 private:
  const fs::path& path_;
  const nlohmann::json& j_;
  std::string where_;
};

GraspEntry RecordFromJson(const fs::path& path, const nlohmann::json& j, size_t i) {
  if (!j.is_object()) ThrowFileError(path, "grasp " + std::to_string(i) + " is not an object");
  const EntryReader r(path, j, i);
  GraspEntry g;
  g.hand = r.String("hand");
  g.object = r.String("object");
  g.q = r.Pose();
  g.method = r.OptString("method");
  g.ik_approach = r.OptString("ik_approach");
  g.index = r.OptInt("index");
  g.rank = r.OptInt("rank");
  g.candidate = r.OptInt("candidate");
  g.tries = r.OptInt("tries");
  if (g.tries && *g.tries < 1) r.Fail("has \"tries\" below 1");
  g.reach_fallbacks = r.OptInt("reach_fallbacks");
  g.seconds = r.OptNumber("seconds");
  g.ik_max_error = r.OptNumber("ik_max_error_m");
  if (r.Has("touch")) {
    const nlohmann::json& t = j["touch"];
    if (!t.is_object()) r.Fail("has a \"touch\" that is not an object");
    TouchRecord touch;
    for (const char* key : {"points", "directions"}) {
      if (!t.contains(key) || !t[key].is_number_integer()) r.Fail(std::string("needs touch.") + key + " as an integer");
    }
    touch.points = JsonInteger<int>(t["points"]);
    touch.directions = JsonInteger<int>(t["directions"]);
    touch.surround = r.Number(t.value("surround", nlohmann::json()), "touch.surround");
    touch.max_penetration = r.Number(t.value("max_penetration_m", nlohmann::json()), "touch.max_penetration_m");
    g.touch = touch;
  }
  g.contacts = r.OptRows("contacts");
  g.normals = r.OptRows("normals");
  g.flags = r.OptList<bool>("flags", [&](const nlohmann::json& v, const std::string& name) {
    if (!v.is_boolean()) r.Fail("has a " + name + " that is not a boolean");
    return v.get<bool>();
  });
  g.likelihoods = r.OptList<double>("likelihoods", [&](const nlohmann::json& v, const std::string& name) {
    const double p = r.Number(v, name);
    if (p < 0 || p > 1) r.Fail("has a " + name + " outside [0, 1]");
    return p;
  });
  g.vertices = r.OptList<int>("vertices", [&](const nlohmann::json& v, const std::string& name) {
    if (!v.is_number_integer() || v.get<long long>() < 0) r.Fail("has a " + name + " that is not a vertex index");
    return JsonInteger<int>(v);
  });
  return g;
}

nlohmann::json Rows(const KeypointRows& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < kGraspKeypoints; ++i) out.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return out;
}

nlohmann::json RecordToJson(const GraspEntry& g) {
  nlohmann::json j = {{"hand", g.hand}, {"object", g.object}, {"q", std::vector<double>(g.q.data(), g.q.data() + g.q.size())}};
  if (g.method) j["method"] = *g.method;
  if (g.ik_approach) j["ik_approach"] = *g.ik_approach;
  if (g.index) j["index"] = *g.index;
  if (g.rank) j["rank"] = *g.rank;
  if (g.candidate) j["candidate"] = *g.candidate;
  if (g.tries) j["tries"] = *g.tries;
  if (g.reach_fallbacks) j["reach_fallbacks"] = *g.reach_fallbacks;
  if (g.seconds) j["seconds"] = *g.seconds;
  if (g.ik_max_error) j["ik_max_error_m"] = *g.ik_max_error;
  if (g.touch) {
    j["touch"] = {{"points", g.touch->points},
                  {"directions", g.touch->directions},
                  {"surround", g.touch->surround},
                  {"max_penetration_m", g.touch->max_penetration}};
  }
  if (g.contacts) j["contacts"] = Rows(*g.contacts);
  if (g.normals) j["normals"] = Rows(*g.normals);
  if (g.flags) j["flags"] = *g.flags;
  if (g.likelihoods) j["likelihoods"] = *g.likelihoods;
  if (g.vertices) j["vertices"] = *g.vertices;
  return j;
}

}  // namespace

GraspsFile ReadGraspsFile(const fs::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  GraspsFile file;
  const nlohmann::json* list = &j;
  nlohmann::json single;
  if (j.is_object() && j.contains("grasps")) {
    list = &j["grasps"];
    if (j.contains("model") && j["model"].is_string()) file.model = j["model"].get<std::string>();
    if (j.contains("method") && j["method"].is_string()) file.method = j["method"].get<std::string>();
    if (j.contains("seed")) {
      if (!j["seed"].is_number_unsigned()) ThrowFileError(path, "\"seed\" must be a non-negative integer");
      file.seed = JsonInteger<uint64_t>(j["seed"]);
    }
  } else if (j.is_object() && j.contains("q")) {
    single = nlohmann::json::array({j});
    list = &single;
  }
  if (!list->is_array()) ThrowFileError(path, "expected {\"grasps\": [...]}, a list of grasps, or one pose file");
  if (list->empty()) ThrowFileError(path, "no grasps in the file");
  for (size_t i = 0; i < list->size(); ++i) file.grasps.push_back(RecordFromJson(path, (*list)[i], i));
  return file;
}

void WriteGraspsFile(const fs::path& path, const GraspsFile& file, int indent) {
  nlohmann::json list = nlohmann::json::array();
  for (const GraspEntry& g : file.grasps) list.push_back(RecordToJson(g));
  nlohmann::json j = {{"grasps", std::move(list)}};
  if (file.model) j["model"] = *file.model;
  if (file.method) j["method"] = *file.method;
  if (file.seed) j["seed"] = *file.seed;
  WriteJsonFileAtomically(path, j, indent);
}

std::vector<GraspEntry> ReadGrasps(const fs::path& path) { return ReadGraspsFile(path).grasps; }

GraspsFile JoinGraspsFiles(const std::vector<fs::path>& files, const fs::path& joined) {
  GraspsFile all;
  for (size_t k = 0; k < files.size(); ++k) {
    GraspsFile part = ReadGraspsFile(files[k]);
    auto agree = [&](auto& kept, const auto& field) {
      if (k == 0) kept = field;
      else if (kept != field) kept.reset();
    };
    agree(all.model, part.model);
    agree(all.method, part.method);
    agree(all.seed, part.seed);
    for (GraspEntry& g : part.grasps) {
      g.hand = RebaseHandRef(g.hand, files[k], joined);
      all.grasps.push_back(std::move(g));
    }
  }
  return all;
}

}  // namespace geomatch
