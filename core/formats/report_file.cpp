#include "core/formats/report_file.h"

#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/json_io.h"

namespace geomatch {
namespace {

nlohmann::json Vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Eigen::VectorXd VectorFrom(const nlohmann::json& j) {
  const std::vector<double> v = j;
  for (double x : v) {
    if (!std::isfinite(x)) throw JsonValueError("a pose value is not finite");
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// A non-negative finite number of a report.
double Measure(const nlohmann::json& j, const char* key) {
  const double v = j.at(key).get<double>();
  if (!std::isfinite(v)) throw JsonValueError(std::string(key) + " is not finite");
  return v;
}

}  // namespace

nlohmann::json ToJson(const GraspOutcome& o) {
  nlohmann::json d = nlohmann::json::array();
  for (double x : o.displacement) d.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  nlohmann::json j = {{"index", o.index},
                      {"hand", o.hand},
                      {"object", o.object},
                      {"success", o.success},
                      {"blew_up", o.blew_up},
                      {"failure", o.failure},
                      {"cause", o.cause},
                      {"lost_at", o.lost_at},
                      {"displacement_m", d},
                      {"trial_contacts", o.trial_contacts},
                      {"initial_penetration_m", o.initial_penetration},
                      {"deepest_point", {o.deepest_point.x(), o.deepest_point.y(), o.deepest_point.z()}},
                      {"contacts", o.contacts},
                      {"settle_displacement_m", o.settle_displacement},
                      {"settle_rotation_rad", o.settle_rotation},
                      {"seconds", o.seconds},
                      {"q", Vector(o.q)}};
  if (!o.method.empty()) j["method"] = o.method;
  if (o.refined_q.size() > 0) j["refined_q"] = Vector(o.refined_q);
  if (o.trials_count > 0) j["trials"] = {{"held", o.trials_held}, {"count", o.trials_count}};
  if (o.epsilon) j["quality"] = {{"epsilon", *o.epsilon}, {"volume", o.volume.value_or(0)}, {"contacts", o.quality_contacts}};
  return j;
}

GraspOutcome OutcomeFromJson(const nlohmann::json& j) {
  GraspOutcome o;
  o.index = JsonInteger<int>(j.at("index"));
  o.hand = j.at("hand");
  o.object = j.at("object");
  o.success = j.at("success");
  o.blew_up = j.at("blew_up");
  o.failure = j.at("failure");
  o.method = j.value("method", std::string());
  o.cause = j.value("cause", std::string());  // reports before issue 46 lack the fields below
  o.lost_at = JsonInteger<int>(j.value("lost_at", nlohmann::json(-1)));
  if (o.index < 0) throw JsonValueError("a grasp index is negative");
  const auto& displacement = j.at("displacement_m");
  if (!displacement.is_array() || displacement.size() != 6) throw JsonValueError("displacement_m needs 6 values");
  for (int k = 0; k < 6; ++k) {
    const auto& v = displacement.at(k);
    o.displacement[k] = v.is_null() ? std::numeric_limits<double>::infinity() : v.get<double>();
  }
  if (j.contains("trial_contacts")) {
    const std::vector<int> c = JsonIntegers<int>(j["trial_contacts"]);
    if (c.size() != 6) throw JsonValueError("trial_contacts needs 6 values");
    std::copy(c.begin(), c.end(), o.trial_contacts.begin());
  }
  o.initial_penetration = Measure(j, "initial_penetration_m");
  if (j.contains("deepest_point")) {
    const Eigen::VectorXd p = VectorFrom(j["deepest_point"]);
    if (p.size() != 3) throw JsonValueError("deepest_point needs 3 values");
    o.deepest_point = p;
  }
  o.contacts = JsonInteger<int>(j.at("contacts"));
  o.settle_displacement = j.value("settle_displacement_m", 0.0);  // reports before issue 25 lack them
  o.settle_rotation = j.value("settle_rotation_rad", 0.0);
  o.seconds = Measure(j, "seconds");
  o.q = VectorFrom(j.at("q"));
  if (j.contains("refined_q")) o.refined_q = VectorFrom(j["refined_q"]);
  if (j.contains("trials")) {
    o.trials_held = JsonInteger<int>(j["trials"].at("held"));
    o.trials_count = JsonInteger<int>(j["trials"].at("count"));
    if (o.trials_count < 0 || o.trials_held < 0 || o.trials_held > o.trials_count) {
      throw JsonValueError("trials: held must be within 0..count");
    }
  }
  if (j.contains("quality")) {
    o.epsilon = Measure(j["quality"], "epsilon");
    o.volume = Measure(j["quality"], "volume");
    o.quality_contacts = JsonInteger<int>(j["quality"].value("contacts", nlohmann::json(0)));
  }
  return o;
}

BatchId MakeBatchId(const std::vector<GraspEntry>& grasps, const std::string& source) {
  nlohmann::json all = nlohmann::json::array();
  for (const GraspEntry& g : grasps) all.push_back({g.hand, g.object, Vector(g.q)});
  return {HashText(all.dump()), source, grasps.size()};
}

nlohmann::json ToJson(const EvalReport& r) {
  nlohmann::json grasps = nlohmann::json::array();
  for (const GraspOutcome& o : r.grasps) grasps.push_back(ToJson(o));
  nlohmann::json j = {{"shard", r.shard},
                      {"batch", {{"id", r.batch.id}, {"size", r.batch.size}, {"source", r.batch.source}}},
                      {"shake_test_revision", r.shake_test_revision},
                      {"shake_test_protocol", r.protocol},
                      {"shake_test_engine", r.engine},
                      {"shake_test_engine_revision", r.engine_revision},
                      {"documentation", "docs/PROTOCOL.md (the tests), docs/FORMATS.md (this file)"},
                      {"diversity_note", "per_object: (a) population std per joint, mean over joints then objects; "
                                         "pooled: (b) sample std of all joint values of the hand's successful grasps"},
                      {"hands", r.summary},
                      {"grasps", grasps}};
  if (r.trials.count > 0) {
    j["trials"] = {{"count", r.trials.count},
                   {"translation_m", r.trials.translation_m},
                   {"rotation_rad", r.trials.rotation_rad},
                   {"seed", r.trials.seed}};
  }
  if (!r.settings.empty()) j["settings"] = r.settings;
  if (r.quality) {
    j["quality"] = {{"cone_edges", r.quality->cone_edges},
                    {"friction", r.quality->friction},
                    {"torque_scale", r.quality->torque_scale},
                    {"space", r.quality->space}};
  }
  return j;
}

EvalReport ReportFromJson(const nlohmann::json& j, const std::filesystem::path& path) {
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array()) {
    ThrowFileError(path, "not an evaluation report (no \"grasps\" list)");
  }
  // A grasps file has a "grasps" list too, of poses without verdicts.
  if (!j["grasps"].empty() && j["grasps"][0].is_object() && !j["grasps"][0].contains("success")) {
    ThrowFileError(path, "not an evaluation report (its grasps have no verdicts: a grasps file? run geomatch eval on it)");
  }
  EvalReport r;
  try {
    r.shard = j.value("shard", std::string("0/1"));
    if (j.contains("batch")) {
      const auto& b = j["batch"];
      if (!b.is_object() || !b.contains("id") || !b.contains("size")) throw JsonValueError("batch needs id and size");
      r.batch = {b.at("id").get<std::string>(), b.value("source", std::string()), JsonInteger<size_t>(b.at("size"))};
    }
    r.shake_test_revision = JsonInteger<int>(j.value("shake_test_revision", nlohmann::json(0)));
    r.protocol = j.value("shake_test_protocol", std::string("gendexgrasp"));
    r.engine = j.value("shake_test_engine", std::string("ode"));
    // Reports before the engine was recorded ran ODE at the shake test's revision.
    r.engine_revision = JsonInteger<int>(j.value("shake_test_engine_revision", nlohmann::json(r.shake_test_revision)));
    if (j.contains("trials")) {
      const auto& t = j["trials"];
      r.trials = {JsonInteger<int>(t.at("count")), Measure(t, "translation_m"), Measure(t, "rotation_rad"),
                  JsonInteger<uint64_t>(t.at("seed"))};
    }
    if (j.contains("settings")) r.settings = j["settings"].get<std::vector<std::string>>();
    if (j.contains("quality")) {
      const auto& q = j["quality"];
      r.quality = QualitySettings{JsonInteger<int>(q.at("cone_edges")), Measure(q, "friction"),
                                  q.at("torque_scale").get<std::string>(), q.at("space").get<std::string>()};
    }
    if (j.contains("hands")) r.summary = j["hands"];
    for (const auto& g : j["grasps"]) r.grasps.push_back(OutcomeFromJson(g));
  } catch (const nlohmann::json::exception& e) {
    ThrowFileError(path, std::string("malformed report: ") + e.what());
  }
  return r;
}

EvalReport ReadReport(const std::filesystem::path& path) { return ReportFromJson(ReadJsonFile(path), path); }

void WriteReport(const std::filesystem::path& path, const EvalReport& report) {
  WriteJsonFileAtomically(path, ToJson(report));
}

}  // namespace geomatch
