#pragma once
// The grasps file: what `geomatch predict`, `geomatch baseline` and the demo write and
// `geomatch eval`, the inspector and the demo read. One reader and one writer, here.
//
//   {"model": "<checkpoint>"?, "method": "random|approach"?, "seed": S?,
//    "grasps": [{"hand": "<name>", "object": "<name>", "q": [t(3), r6(6), joints...],
//                optional: "method", "index", "rank", "candidate", "tries", "seconds",
//                "touch": {"points", "directions", "surround", "max_penetration_m"},
//                "contacts": [[x, y, z] x 6], "normals": [[x, y, z] x 6],   (object frame, m)
//                "flags": [bool x 6], "likelihoods": [p x 6], "vertices": [v x 6],
//                "reach_fallbacks", "ik_max_error_m", "ik_approach": "palm|centroid"}, ...]}
// A bare list of grasp entries, or one pose file (hand, q, object), reads as a grasps file too.
// q is in MultiDex layout (docs/PROTOCOL.md, "Inputs and point clouds"); its size is checked
// against the hand when the hand is loaded.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace geomatch {

inline constexpr int kGraspKeypoints = 6;  // one contact per hand keypoint (= kNumKeypoints)
using KeypointRows = Eigen::Matrix<double, kGraspKeypoints, 3>;

// How a pose touches the object (core/ik/grasp_touch.h computes it), as recorded.
struct TouchRecord {
  int points = 0, directions = 0;
  double surround = 0, max_penetration = 0;  // cosine; metres
};

struct GraspEntry {
  std::string hand, object;
  Eigen::VectorXd q;
  // What the method that made the grasp records; absent fields are not written.
  std::optional<std::string> method, ik_approach;
  std::optional<int> index, rank, candidate, reach_fallbacks;
  std::optional<int> tries;  // the grasp is the best-touching of this many tries (predict/baseline --tries)
  std::optional<double> seconds, ik_max_error;
  std::optional<TouchRecord> touch;
  std::optional<KeypointRows> contacts, normals;
  std::optional<std::array<bool, kGraspKeypoints>> flags;
  std::optional<std::array<double, kGraspKeypoints>> likelihoods;
  std::optional<std::array<int, kGraspKeypoints>> vertices;
};

struct GraspsFile {
  std::optional<std::string> model, method;
  std::optional<uint64_t> seed;
  std::vector<GraspEntry> grasps;
};

// Throws geomatch::Error naming the file and the entry (missing keys, wrong types, non-finite
// values, a list of the wrong length). An empty list is an error.
GraspsFile ReadGraspsFile(const std::filesystem::path& path);
// Atomic (temporary file renamed into place); indent -1 writes one line.
void WriteGraspsFile(const std::filesystem::path& path, const GraspsFile& file, int indent = 2);

// The entries alone, for callers that need nothing of the header.
std::vector<GraspEntry> ReadGrasps(const std::filesystem::path& path);

// The entries of `files`, in order, as one grasps file that will be written at `joined`: a URDF
// hand's path is rebased from the file it was in onto `joined`. The header keeps a field only
// where every file agrees on it.
GraspsFile JoinGraspsFiles(const std::vector<std::filesystem::path>& files, const std::filesystem::path& joined);

}  // namespace geomatch
