#include "core/data/grasp_dataset.h"
#include "core/hand/kinematics.h"
#include "core/common/input_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/geometry/point_cloud_io.h"

namespace geomatch {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "geomatch-grasps";
constexpr int kVersion = 1;

std::string Where(const fs::path& path, int line) { return path.string() + ":" + std::to_string(line); }

// The records of one grasps file. A last line without its newline is a write cut short: with
// `torn_ok` it is reported through `valid_bytes` (the length to keep), otherwise it is an error.
std::vector<GraspRecord> ReadRecords(const fs::path& path, bool torn_ok, size_t* valid_bytes, bool* torn) {
  // A data set's log holds every attempt: the binary cap, not the text one.
  CheckInputFile(path, kMaxBinaryInputBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowFileError(path, "cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<GraspRecord> records;
  size_t start = 0;
  int line = 0;
  *torn = false;
  while (start < text.size()) {
    ++line;
    const size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      if (!torn_ok) {
        throw Error(Where(path, line) + ": truncated record (the run writing it stopped mid-line; "
                    "rerun the same `geomatch synth` command to repair and resume)");
      }
      *torn = true;
      break;
    }
    const std::string row = text.substr(start, nl - start);
    start = nl + 1;
    if (row.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(row);
    } catch (const nlohmann::json::exception&) {
      throw Error(Where(path, line) + ": not a JSON record (corrupt grasps file)");
    }
    records.push_back(RecordFromJson(j, Where(path, line)));
  }
  if (valid_bytes) *valid_bytes = *torn ? start : text.size();
  return records;
}

nlohmann::json ManifestToJson(const Manifest& m) {
  nlohmann::json j = {{"format", kFormat}, {"version", kVersion}, {"id", m.id}, {"generator", m.generator}};
  j["hands"] = nlohmann::json::object();
  for (const auto& [name, h] : m.hands) {
    j["hands"][name] = {{"dof", h.dof}, {"joints", h.joints}, {"keypoints", h.keypoints},
                        {"keypoints_hash", h.keypoints_hash}};
    if (!h.source.empty()) j["hands"][name]["source"] = h.source;
    if (!h.collision_matrix.empty()) j["hands"][name]["collision_matrix"] = h.collision_matrix;
    if (!h.mimic_limits.empty()) j["hands"][name]["mimic_limits"] = h.mimic_limits;
  }
  j["objects"] = nlohmann::json::object();
  for (const auto& [name, o] : m.objects) {
    j["objects"][name] = {{"cloud", o.cloud}, {"points", o.points}, {"source", o.source}};
  }
  return j;
}

Manifest ManifestFromJson(const nlohmann::json& j, const fs::path& path) {
  auto fail = [&](const std::string& what) -> Manifest { ThrowFileError(path, what); };
  if (!j.is_object() || j.value("format", "") != kFormat) return fail("is not a geomatch grasp data-set manifest");
  if (j.value("version", 0) != kVersion) {
    return fail("has format version " + j.value("version", nlohmann::json(0)).dump() + ", this build reads " +
                std::to_string(kVersion));
  }
  Manifest m;
  try {
    m.id = j.at("id").get<std::string>();
    m.generator = j.at("generator");
    for (const auto& [name, h] : j.at("hands").items()) {
      ManifestHand hand;
      hand.source = h.value("source", "");
      hand.collision_matrix = h.value("collision_matrix", "");
      hand.mimic_limits = h.value("mimic_limits", "");
      hand.dof = JsonInteger<int>(h.at("dof"));
      hand.joints = h.at("joints").get<std::vector<std::string>>();
      hand.keypoints = h.at("keypoints");
      hand.keypoints_hash = h.at("keypoints_hash").get<std::string>();
      if (hand.dof < 0 || static_cast<int>(hand.joints.size()) != hand.dof) {
        return fail("hand '" + name + "' has " + std::to_string(hand.joints.size()) + " joint names for " +
                    std::to_string(hand.dof) + " DOF");
      }
      if (HashText(hand.keypoints.dump()) != hand.keypoints_hash) {
        return fail("hand '" + name + "': keypoints do not match their hash (edited by hand?)");
      }
      m.hands[name] = std::move(hand);
    }
    for (const auto& [name, o] : j.at("objects").items()) {
      m.objects[name] = {o.at("cloud").get<std::string>(), JsonInteger<int>(o.at("points")), o.value("source", name)};
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("malformed manifest: ") + e.what());
  }
  return m;
}

// An exclusive lock on <dir>/manifest.lock for the life of the object.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    const fs::path path = dir / "manifest.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) ThrowFileError(path, std::string("cannot lock: ") + std::strerror(errno));
  }
  ~DirLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }

 private:
  int fd_ = -1;
};

}  // namespace

nlohmann::json ToJson(const GraspRecord& r) {
  return {{"hand", r.hand},
          {"object", r.object},
          {"attempt", r.attempt},
          {"seed", r.seed},
          {"kept", r.kept},
          {"q", std::vector<double>(r.q.data(), r.q.data() + r.q.size())},
          {"metrics", r.metrics},
          {"rejection", r.rejection}};
}

GraspRecord RecordFromJson(const nlohmann::json& j, const std::string& where) {
  GraspRecord r;
  try {
    r.hand = j.at("hand").get<std::string>();
    r.object = j.at("object").get<std::string>();
    r.attempt = JsonInteger<int>(j.at("attempt"));
    r.seed = JsonInteger<uint64_t>(j.at("seed"));
    r.kept = j.at("kept").get<bool>();
    const auto q = j.at("q").get<std::vector<double>>();
    r.q = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
    r.metrics = j.value("metrics", nlohmann::json::object());
    r.rejection = j.value("rejection", "");
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": bad grasp record (" + std::string(e.what()) + ")");
  }
  if (!r.q.allFinite()) throw Error(where + ": grasp record has non-finite q values");
  if (r.attempt < 0) throw Error(where + ": grasp record has a negative attempt number");
  return r;
}

Manifest ReadManifest(const fs::path& dir) {
  const fs::path path = dir / "manifest.json";
  if (!fs::exists(path)) ThrowFileError(path, "not found (is '" + dir.string() + "' a grasp data set?)");
  return ManifestFromJson(ReadJsonFile(path), path);
}

Manifest UpdateManifest(const fs::path& dir, const Manifest& update) {
  fs::create_directories(dir);
  DirLock lock(dir);
  const fs::path path = dir / "manifest.json";
  Manifest m = update;
  m.id = HashText(update.generator.dump());
  if (fs::exists(path)) {
    m = ReadManifest(dir);
    if (m.generator != update.generator) {
      ThrowFileError(path, "was made with other generator settings (" + m.generator.dump() + "); use another --out");
    }
    for (const auto& [name, hand] : update.hands) {
      const auto it = m.hands.find(name);
      if (it == m.hands.end()) {
        m.hands[name] = hand;
      } else if (it->second.keypoints_hash != hand.keypoints_hash || it->second.joints != hand.joints) {
        ThrowFileError(path, "already has hand '" + name + "' with other keypoints or joints; use another --out");
      } else if (it->second.collision_matrix != hand.collision_matrix ||
                 it->second.mimic_limits != hand.mimic_limits) {
        ThrowFileError(path, "already has hand '" + name +
                                 "' synthesised with another self-collision matrix (" +
                                 it->second.collision_matrix + ", now " + hand.collision_matrix +
                                 ") or mimic_limits; use another --out");
      }
    }
    for (const auto& [name, object] : update.objects) m.objects.emplace(name, object);
  }
  WriteJsonFileAtomically(path, ManifestToJson(m));
  return m;
}

fs::path DatasetGraspsPath(const fs::path& dir, const std::string& hand, int shard, int shards) {
  if (shards <= 1) return dir / "grasps" / (hand + ".jsonl");
  return dir / "grasps" / (hand + ".shard-" + std::to_string(shard) + "-of-" + std::to_string(shards) + ".jsonl");
}

fs::path CloudFile(const fs::path& dir, const std::string& object) { return dir / "clouds" / (object + ".ply"); }

void CreateDatasetFolder(const fs::path& out, const std::function<void(const fs::path&)>& fill) {
  if (fs::exists(out)) ThrowFileError(out, "already exists; write the data set into a new folder");
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path staging = parent / ("." + out.filename().string() + ".writing-" + std::to_string(::getpid()));
  fs::remove_all(staging);
  try {
    fs::create_directories(staging);
    fill(staging);
    fs::remove(staging / "manifest.lock");
    GraspDataset::Open(staging);  // what was written reads back
    fs::rename(staging, out);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }
}

RecordWriter::RecordWriter(const fs::path& path) : path_(path) {
  fs::create_directories(path.parent_path());
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) ThrowFileError(path, std::string("cannot open for appending: ") + std::strerror(errno));
  // One writer per grasps file, for its whole life: two synth runs appending to one file gave
  // duplicate attempts that every reader then rejects. A killed run's workers die with it
  // (ProcessPool), a moment later: wait up to a second for their lock to go.
  int locked = -1, err = 0;
  for (int attempt = 0; attempt < 20 && locked != 0; ++attempt) {
    if (attempt > 0) ::usleep(50000);
    locked = ::flock(fd_, LOCK_EX | LOCK_NB);
    err = errno;
    if (locked != 0 && err != EWOULDBLOCK) break;
  }
  if (locked != 0) {
    ::close(fd_);
    fd_ = -1;
    ThrowFileError(path, err == EWOULDBLOCK ? "another synth is writing this grasps file (same data set, hand and shard): "
                                              "wait for it to finish, or give this run another --out or --shard"
                                            : std::string("cannot lock: ") + std::strerror(err));
  }
  try {
    size_t valid = 0;
    existing_ = ReadRecords(path, /*torn_ok=*/true, &valid, &repaired_);
    if (repaired_ && ::truncate(path.c_str(), static_cast<off_t>(valid)) != 0) {
      ThrowFileError(path, std::string("cannot cut off the torn last line: ") + std::strerror(errno));
    }
  } catch (...) {
    ::close(fd_);  // and the lock with it
    fd_ = -1;
    throw;
  }
}

RecordWriter::~RecordWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void RecordWriter::Append(const GraspRecord& record) {
  const std::string line = ToJson(record).dump() + "\n";
  // One write per line: a crash leaves at most one line without its newline, which the next
  // open cuts off.
  size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ThrowFileError(path_, std::string("cannot append a record: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
  if (::fdatasync(fd_) != 0) ThrowFileError(path_, std::string("cannot sync: ") + std::strerror(errno));
}

GraspDataset GraspDataset::Open(const fs::path& dir) {
  GraspDataset d;
  d.dir_ = dir;
  d.manifest_ = ReadManifest(dir);
  std::vector<fs::path> files;
  if (fs::is_directory(dir / "grasps")) {
    for (const auto& entry : fs::directory_iterator(dir / "grasps")) {
      if (entry.path().extension() == ".jsonl") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::map<std::tuple<std::string, std::string, int>, std::string> seen;
  for (const fs::path& file : files) {
    bool torn = false;
    std::vector<GraspRecord> records = ReadRecords(file, /*torn_ok=*/false, nullptr, &torn);
    int line = 0;
    for (GraspRecord& r : records) {
      const std::string where = Where(file, ++line);
      const auto hand = d.manifest_.hands.find(r.hand);
      if (hand == d.manifest_.hands.end()) throw Error(where + ": hand '" + r.hand + "' is not in the manifest");
      if (!d.manifest_.objects.count(r.object)) throw Error(where + ": object '" + r.object + "' is not in the manifest");
      if (r.q.size() != kPoseJoints + hand->second.dof) {
        throw Error(where + ": q has " + std::to_string(r.q.size()) + " values, hand '" + r.hand + "' needs " +
                    std::to_string(kPoseJoints + hand->second.dof));
      }
      const auto key = std::make_tuple(r.hand, r.object, r.attempt);
      const auto [it, fresh] = seen.emplace(key, where);
      if (!fresh) throw Error(where + ": attempt " + std::to_string(r.attempt) + " on '" + r.object + "' is also at " + it->second);
      d.records_.push_back(std::move(r));
    }
  }
  return d;
}

std::vector<const GraspRecord*> GraspDataset::Kept(const std::string& hand, const std::string& object) const {
  std::vector<const GraspRecord*> out;
  for (const GraspRecord& r : records_) {
    if (r.kept && r.hand == hand && (object.empty() || r.object == object)) out.push_back(&r);
  }
  return out;
}

PointCloud GraspDataset::Cloud(const std::string& object) const {
  const auto it = manifest_.objects.find(object);
  if (it == manifest_.objects.end()) throw Error("object '" + object + "' is not in the data set " + dir_.string());
  PointCloud cloud = ReadPointCloud(dir_ / it->second.cloud);
  if (cloud.Size() != it->second.points || cloud.normals.rows() != cloud.Size()) {
    ThrowFileError(dir_ / it->second.cloud, "has " + std::to_string(cloud.Size()) + " points" +
                                                (cloud.normals.rows() ? "" : " without normals") + ", the manifest says " +
                                                std::to_string(it->second.points) + " with normals");
  }
  return cloud;
}

}  // namespace geomatch
