#pragma once
// The on-disk grasp data set (MultiDex-style training data made by `geomatch synth`):
//
//   <dir>/manifest.json   {"format": "geomatch-grasps", "version": 1, "id": "<16 hex>",
//                          "hands":   {"<hand>": {"dof": n, "joints": [names, MultiDex order],
//                                                 "keypoints": {keypoint JSON},
//                                                 "keypoints_hash": "<16 hex>"}},
//                          "objects": {"<object>": {"cloud": "clouds/<object>.ply", "points": 2048,
//                                                   "source": "<name or mesh file>"}},
//                          "generator": {settings the records were made with}}
//   <dir>/clouds/<object>.ply   object point cloud with normals (2048 points, seeded)
//   <dir>/grasps/<hand>.jsonl  (or <hand>.shard-I-of-N.jsonl) one attempt per line:
//       {"hand", "object", "attempt": k, "seed", "kept": bool, "q": [9 + dof],
//        "metrics": {energy terms and shake-test results}, "rejection": "" or why not kept}
//   <dir>/labels/<hand>-n<points>.bin   contact-label cache written by training (contact_labels.h)
//
// Lines are appended and fsync'ed one by one, so a killed run loses at most the line being
// written; RecordWriter repairs such a torn tail when the run resumes. Readers refuse anything
// else that is wrong, naming the file and line. The id identifies the generator settings, so
// checkpoints can say which data set they were trained on.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/common/hash.h"
#include "core/geometry/point_cloud.h"

namespace geomatch {

struct GraspRecord {
  std::string hand, object;
  int attempt = 0;
  uint64_t seed = 0;
  bool kept = false;
  Eigen::VectorXd q;        // MultiDex layout
  nlohmann::json metrics = nlohmann::json::object();
  std::string rejection;
};
nlohmann::json ToJson(const GraspRecord& r);
// Throws geomatch::Error (with `where` in the message) on missing keys or bad values.
GraspRecord RecordFromJson(const nlohmann::json& j, const std::string& where);

struct ManifestHand {
  // What resolves the hand (core/hand/hand_ref.h), relative to the data-set folder: empty (the
  // key is the hand's name) or a URDF path, for hands given as URDF files.
  std::string source;
  int dof = 0;
  std::vector<std::string> joints;
  nlohmann::json keypoints;
  std::string keypoints_hash;
  // Written by synth: the hash of the self-collision matrix synthesis kept the links apart by
  // (core/synth/collision_matrix.h), and the profile's mimic_limits when not "narrow". Empty in
  // data sets made before either existed (or imported).
  std::string collision_matrix;
  std::string mimic_limits;
};
struct ManifestObject {
  std::string cloud;   // relative to the data-set folder
  int points = 0;
  std::string source;  // the name or mesh file the object was loaded from
};
struct Manifest {
  std::string id;
  std::map<std::string, ManifestHand> hands;
  std::map<std::string, ManifestObject> objects;
  nlohmann::json generator = nlohmann::json::object();
};

Manifest ReadManifest(const std::filesystem::path& dir);
// Merges `update` into <dir>/manifest.json under a lock (shards may run at once) and returns the
// result. Throws if the data set was made with other generator settings, or a hand is already
// there with other keypoints or joints.
Manifest UpdateManifest(const std::filesystem::path& dir, const Manifest& update);

// Appends records to one grasps file. Opening reads what is already there (so a run resumes
// where it stopped) and cuts off a torn last line left by a crash.
class RecordWriter {
 public:
  explicit RecordWriter(const std::filesystem::path& path);
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  const std::vector<GraspRecord>& existing() const { return existing_; }
  bool repaired() const { return repaired_; }  // a torn line was cut off
  void Append(const GraspRecord& record);      // one line, flushed and fsync'ed

 private:
  std::filesystem::path path_;
  std::vector<GraspRecord> existing_;
  bool repaired_ = false;
  int fd_ = -1;
};

// The name a grasps file has for a hand (and shard: i of n, n > 1).
std::filesystem::path DatasetGraspsPath(const std::filesystem::path& dir, const std::string& hand, int shard = 0,
                                 int shards = 1);
std::filesystem::path CloudFile(const std::filesystem::path& dir, const std::string& object);

// Makes the data set folder `out`, which must not exist: `fill` writes into a staging folder
// beside it, renamed to `out` only when `fill` returns and the result opens as a data set. On any
// error nothing is left behind.
void CreateDatasetFolder(const std::filesystem::path& out, const std::function<void(const std::filesystem::path&)>& fill);

// A whole data set, validated: every record's hand and object are in the manifest, q has the
// hand's size and finite values, no attempt appears twice.
class GraspDataset {
 public:
  static GraspDataset Open(const std::filesystem::path& dir);
  const std::filesystem::path& dir() const { return dir_; }
  const Manifest& manifest() const { return manifest_; }
  const std::vector<GraspRecord>& records() const { return records_; }  // kept and rejected
  // Kept records of a hand (and object, if given), in file order.
  std::vector<const GraspRecord*> Kept(const std::string& hand, const std::string& object = "") const;
  PointCloud Cloud(const std::string& object) const;

 private:
  std::filesystem::path dir_;
  Manifest manifest_;
  std::vector<GraspRecord> records_;
};

}  // namespace geomatch
