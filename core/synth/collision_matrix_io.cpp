// The collision matrix's cache (CacheFolder()/collision_matrix/<key>.json) and the user's
// override file (SRDF <disable_collisions>/<enable_collisions>).
#include <tinyxml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/input_file.h"
#include "core/common/json_io.h"
#include "core/common/xml_check.h"
#include "core/sim/convex_decomposition.h"
#include "core/synth/collision_matrix.h"

namespace geomatch {
namespace fs = std::filesystem;
namespace {

constexpr const char* kCacheFormat = "geomatch-collision-matrix";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Everything the matrix depends on: the URDF's bytes, the model as loaded (the profile's
// choices show in its limits and couplings), the spheres (the meshes show in them), the settings.
std::string CacheKey(const HandModel& hand, const HandCollision& spheres,
                     const CollisionMatrixSettings& settings) {
  std::ostringstream s;
  s.precision(17);
  s << ReadText(hand.urdf_path()) << '\n';
  for (const Joint& j : hand.joints()) {
    s << j.name << ' ' << j.parent_link << ' ' << j.child_link << ' ' << j.dof << ' ' << j.lower
      << ' ' << j.upper << ' ' << j.coupling.dof << ' ' << j.coupling.multiplier << ' '
      << j.coupling.offset << '\n';
  }
  for (const auto& sphere : spheres.spheres) {
    s << sphere.link << ' ' << sphere.centre.transpose() << ' ' << sphere.radius << '\n';
  }
  s << hand.profile().rest_fraction << ' ' << settings.tolerance << ' ' << settings.always_fraction
    << ' ' << settings.min_samples << ' ' << settings.batch << ' ' << settings.max_samples << ' '
    << settings.seed << ' ' << settings.version;
  return HashText(s.str());
}

nlohmann::json ToJson(const HandModel& hand, const CollisionMatrix& m, const std::string& key,
                      int version) {
  nlohmann::json pairs = nlohmann::json::array();
  for (const CollisionPair& p : m.pairs) {
    pairs.push_back({hand.links()[p.a].name, hand.links()[p.b].name, CollisionReasonName(p.reason),
                     p.fraction});
  }
  return {{"format", kCacheFormat}, {"version", version},   {"key", key},
          {"hand", hand.name()},    {"samples", m.samples}, {"last_change", m.last_change},
          {"stable", m.stable},     {"seconds", m.seconds}, {"pairs", pairs}};
}

CollisionReason ParseReason(const std::string& name) {
  for (const CollisionReason r :
       {CollisionReason::kChecked, CollisionReason::kAdjacent, CollisionReason::kDefault,
        CollisionReason::kAlways, CollisionReason::kNever}) {
    if (name == CollisionReasonName(r)) return r;
  }
  throw Error("bad reason '" + name + "'");
}

// A cached matrix, checked against the hand: the same key, every pair of links with geometry
// once. Throws on anything else (the caller recomputes).
CollisionMatrix FromJson(const HandModel& hand, const HandCollision& spheres,
                         const nlohmann::json& j, const std::string& key, int version) {
  if (j.at("format") != kCacheFormat || j.at("version") != version || j.at("key") != key)
    throw Error("stale");
  CollisionMatrix m;
  m.num_links = static_cast<int>(hand.links().size());
  std::set<int> with_geometry;
  for (const auto& s : spheres.spheres) with_geometry.insert(s.link);
  for (const auto& p : j.at("pairs")) {
    CollisionPair pair{hand.LinkIndex(p.at(0).get<std::string>()),
                       hand.LinkIndex(p.at(1).get<std::string>()),
                       ParseReason(p.at(2).get<std::string>()), p.at(3).get<double>(), ""};
    if (!with_geometry.count(pair.a) || !with_geometry.count(pair.b) || pair.a >= pair.b)
      throw Error("bad pair");
    m.pairs.push_back(pair);
  }
  const size_t n = with_geometry.size();
  if (m.pairs.size() != n * (n - 1) / 2) throw Error("pairs missing");
  m.Index();
  for (const CollisionPair& p : m.pairs) {
    if (m.Find(p.a, p.b) != &p) throw Error("pair twice");
  }
  m.samples = j.at("samples").get<int>();
  m.last_change = j.at("last_change").get<int>();
  m.stable = j.at("stable").get<bool>();
  m.from_cache = true;
  return m;
}

// The pair of two links named by an override element, checked.
std::pair<int, int> NamedPair(const HandModel& hand, const fs::path& file, const TiXmlElement& e) {
  const char* n1 = e.Attribute("link1");
  const char* n2 = e.Attribute("link2");
  const std::string where = "<" + std::string(e.Value()) + "> at line " + std::to_string(e.Row());
  if (!n1 || !n2) ThrowFileError(file, where + " needs link1 and link2");
  const int a = hand.LinkIndex(n1), b = hand.LinkIndex(n2);
  for (const auto& [index, name] : {std::pair<int, const char*>{a, n1}, {b, n2}}) {
    if (index < 0)
      ThrowFileError(file, where + " names link '" + name + "', which hand '" + hand.name() +
                               "' does not have");
  }
  if (a == b) ThrowFileError(file, where + " pairs link '" + std::string(n1) + "' with itself");
  return {std::min(a, b), std::max(a, b)};
}

}  // namespace

void ApplyCollisionOverride(const HandModel& hand, const fs::path& file, CollisionMatrix* matrix) {
  CheckInputFile(file, kMaxTextInputBytes);
  const std::string text = ReadText(file);
  CheckXmlWellFormed(text, file);
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  if (doc.Error()) ThrowFileError(file, std::string("cannot parse XML: ") + doc.ErrorDesc());
  const TiXmlElement* root = doc.RootElement();
  if (!root || std::string(root->Value()) != "robot")
    ThrowFileError(file, "the root element must be <robot>");
  // What the rest of an SRDF says is not about collisions between the hand's links.
  static const std::set<std::string> kIgnored = {"group",         "group_state",
                                                 "end_effector",  "virtual_joint",
                                                 "passive_joint", "link_sphere_approximation"};
  std::vector<const TiXmlElement*> defaults, disables, enables;
  for (const TiXmlElement* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string name = e->Value();
    if (name == "disable_collisions") {
      disables.push_back(e);
    } else if (name == "enable_collisions") {
      enables.push_back(e);
    } else if (name == "disable_default_collisions") {
      defaults.push_back(e);
    } else if (!kIgnored.count(name)) {
      ThrowFileError(
          file,
          "unknown element <" + name + "> at line " + std::to_string(e->Row()) +
              " (expected disable_collisions, enable_collisions or disable_default_collisions)");
    }
  }
  const std::string label = file.filename().string();
  // SRDF's order: a link's default off first, then the pairs turned off, then those turned on.
  for (const TiXmlElement* e : defaults) {
    const char* name = e->Attribute("link");
    const int l = name ? hand.LinkIndex(name) : -1;
    if (l < 0) {
      ThrowFileError(file, "<disable_default_collisions> at line " + std::to_string(e->Row()) +
                               " names link '" + (name ? name : "") + "', which hand '" +
                               hand.name() + "' does not have");
    }
    for (CollisionPair& p : matrix->pairs) {
      if (p.a == l || p.b == l)
        p = {p.a, p.b, CollisionReason::kUser, p.fraction, "all of its collisions, " + label};
    }
  }
  for (const TiXmlElement* e : disables) {
    const auto [a, b] = NamedPair(hand, file, *e);
    const char* reason = e->Attribute("reason");
    // A link without geometry collides with nothing: turning it off changes nothing.
    if (CollisionPair* p = matrix->Find(a, b)) {
      p->reason = CollisionReason::kUser;
      p->note = (reason ? std::string(reason) + ", " : std::string()) + label;
    }
  }
  for (const TiXmlElement* e : enables) {
    const auto [a, b] = NamedPair(hand, file, *e);
    CollisionPair* p = matrix->Find(a, b);
    if (!p) {
      ThrowFileError(file, "<enable_collisions> at line " + std::to_string(e->Row()) + ": link '" +
                               hand.links()[hand.links()[a].visuals.empty() ? a : b].name +
                               "' has no geometry, so nothing of it can collide");
    }
    p->reason = CollisionReason::kChecked;
    p->note = "enabled by " + label;
  }
  matrix->override_file = fs::absolute(file).lexically_normal().string();
}

CollisionMatrix HandCollisionMatrix(const HandModel& hand, const std::string& override_file) {
  const CollisionMatrixSettings settings;
  const HandCollision spheres = MakeSelfCollisionSpheres(hand);
  const std::string key = CacheKey(hand, spheres, settings);
  const fs::path file = CacheFolder() / "collision_matrix" / (key + ".json");
  CollisionMatrix m;
  bool cached = false;
  std::error_code ec;
  if (fs::exists(file, ec)) {
    try {
      m = FromJson(hand, spheres, ReadJsonFile(file), key, settings.version);
      cached = true;
    } catch (const std::exception&) {
      // Damaged, stale or from another layout: made again below and rewritten.
    }
  }
  if (!cached) {
    m = ComputeCollisionMatrix(hand, spheres, settings);
    try {
      WriteJsonFileAtomically(file, ToJson(hand, m, key, settings.version), -1);
    } catch (const Error&) {
      // A cache that cannot be written costs time, not correctness.
    }
  }
  if (!override_file.empty()) ApplyCollisionOverride(hand, override_file, &m);
  return m;
}

}  // namespace geomatch
