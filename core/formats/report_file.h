#pragma once
// The eval report: what `geomatch eval` writes and eval --merge, the demo, `dataset
// from-grasps`, the inspector and Python read. One typed report, one validating reader, one
// atomic writer, and the identity of the batch of grasps it is of. docs/FORMATS.md shows it.
//
//   {"shard": "0/1", "batch": {"id", "size", "source"},
//    "shake_test_revision": 3, "shake_test_protocol": "gendexgrasp|gravity",
//    "shake_test_engine": "ode|mujoco", "shake_test_engine_revision": N,
//    "trials": {"count", "translation_m", "rotation_rad", "seed"}?,      (success probability)
//    "quality": {"cone_edges", "friction", "torque_scale", "space"}?,   (epsilon and volume)
//    "hands": {...summary, written, not read back...},
//    "grasps": [{"index", "hand", "object", "success", "blew_up", "failure", "cause", "lost_at",
//                "displacement_m": [6, null for a blow-up], "trial_contacts": [6],
//                "initial_penetration_m", "deepest_point": [x, y, z], "contacts",
//                "settle_displacement_m", "settle_rotation_rad", "seconds", "q": [...],
//                "refined_q": [...]?, "trials": {"held", "count"}?,
//                "quality": {"epsilon", "volume", "contacts"}?}, ...]}
// Reports made before a field existed read with its old meaning: no revision is 0, no protocol
// the paper's, no engine ODE at the shake-test revision.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/formats/grasps_file.h"

namespace geomatch {

// One grasp's physics test as the report keeps it (the encoding of a shake result: core/eval
// fills it from core/sim's ShakeResult, and worker processes send it to their parent).
struct GraspOutcome {
  int index = 0;  // position in the grasps file (kept through shards and merges)
  std::string hand, object;
  std::string method;  // the grasps file's method of the grasp, when it says one
  bool success = false, blew_up = false;
  std::string failure;
  std::string cause;  // "penetration", "push", "trial", "blow-up", "error" or "" (held)
  int lost_at = -1;   // the push or trial that lost the object (0..5: +x, -x, +y, -y, +z, -z)
  std::array<double, 6> displacement{};  // m per push window or trial; infinite after a blow-up
  std::array<int, 6> trial_contacts{};   // gravity: contact points at each trial's end
  double initial_penetration = 0;        // m
  Eigen::Vector3d deepest_point = Eigen::Vector3d::Zero();  // world, m: where the gate measured it
  int contacts = 0;
  // How far the object moved (m) and turned (rad) before the pushes (the paper's settle; 0 for
  // the gravity test, which has none): a "held" grasp that tipped the object over is a lucky one.
  double settle_displacement = 0, settle_rotation = 0;
  double seconds = 0;
  Eigen::VectorXd q;          // the evaluated pose (MultiDex layout)
  Eigen::VectorXd refined_q;  // the drive targets after the refinement (empty when unknown)
  // Success probability: of `trials_count` runs from randomly perturbed poses, how many held
  // (0 of 0 when not asked for). The verdict above is the unperturbed run, not among them.
  int trials_held = 0, trials_count = 0;
  // Grasp quality at the settled contacts (core/eval/grasp_quality.h), when asked for.
  std::optional<double> epsilon, volume;
  int quality_contacts = 0;
};
nlohmann::json ToJson(const GraspOutcome& o);
// Throws nlohmann::json::exception (the readers name the file) on missing or mistyped fields.
GraspOutcome OutcomeFromJson(const nlohmann::json& j);

// What batch a report's grasps come from: a hash of every grasp (hand, object, q) in the order
// evaluated, and how many there are. Shards of one batch share it; eval --merge checks that, and
// dataset from-grasps checks that a report is of the grasps it is given.
struct BatchId {
  std::string id, source;
  size_t size = 0;
};
BatchId MakeBatchId(const std::vector<GraspEntry>& grasps, const std::string& source);

// How the trials of a success probability perturb a grasp (the report records it).
struct TrialSettings {
  int count = 0;                // 0: no trials
  double translation_m = 0;     // the base moves by a translation uniform in a ball this large
  double rotation_rad = 0;      // and turns about a uniform axis by an angle uniform in [0, this]
  uint64_t seed = 0;
};

// The conventions of the quality measures (present when they were computed).
struct QualitySettings {
  int cone_edges = 0;
  double friction = 0;
  std::string torque_scale, space;  // in words: "object radius", "union (L1)"
};

struct EvalReport {
  std::string shard = "0/1";
  BatchId batch;
  int shake_test_revision = 0;
  std::string protocol = "gendexgrasp", engine = "ode";
  int engine_revision = 0;
  TrialSettings trials;
  // Numbers of the test set away from the protocol's table (eval --set key=value), for
  // sensitivity studies; empty for the protocol as it is.
  std::vector<std::string> settings;
  std::optional<QualitySettings> quality;
  nlohmann::json summary = nlohmann::json::object();  // "hands": derived, written for readers
  std::vector<GraspOutcome> grasps;
};

// Throws geomatch::Error naming the file: not a report, a malformed outcome, a bad batch.
EvalReport ReadReport(const std::filesystem::path& path);
// The same from a report already parsed; `path` names it in errors.
EvalReport ReportFromJson(const nlohmann::json& j, const std::filesystem::path& path);
nlohmann::json ToJson(const EvalReport& report);
// Atomic (temporary file renamed into place).
void WriteReport(const std::filesystem::path& path, const EvalReport& report);

}  // namespace geomatch
