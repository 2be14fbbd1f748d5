#pragma once
// A hand's self-collision matrix: which pairs of its links synthesis keeps apart, found the way
// MoveIt's Setup Assistant finds the SRDF's disabled pairs (our own implementation). Every pair
// of links with geometry is either checked or disabled for one recorded reason, decided in order:
//   adjacent  joined by one joint, after fixed joints merge links into one body and bodies
//             without geometry pass their neighbours on (a finger hung from an empty link);
//   default   in collision at the rest pose (the touch is by design: a closed linkage's bars,
//             finger bases side by side);
//   always    in collision in at least 95% of the joint-space samples;
//   never     in collision in no sample;
//   user      disabled by an override file (`--collisions`, SRDF <disable_collisions>).
// Collision: two links' self-collision spheres (MakeHandCollision with kSelfSphereSpacing and
// kSelfSpheresPerLink, the spheres synthesis keeps apart) overlap by more than the settings'
// tolerance (0: any overlap, as MoveIt counts any contact).
//
// Samples: uniform in the actuated joints' limits (seeded), in batches; sampling stops once no
// pair has changed class (never / always / checked, by its count so far) over the last half of
// the samples, at min_samples at the least and max_samples at the most (then `stable` is false).
// A pair that collides in a fraction p of the joint space is first seen after about 1/p samples,
// so "stable over the last half" at N samples means no pair with p above about 2/N is still
// called never (N = 2000: 0.1% of the joint space).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/hand/hand_model.h"
#include "core/sim/sim_assets.h"

namespace geomatch {

// The self-collision spheres of synthesis (coarse: about 12 mm apart, at most 12 per link).
inline constexpr double kSelfSphereSpacing = 0.012;
inline constexpr int kSelfSpheresPerLink = 12;
HandCollision MakeSelfCollisionSpheres(const HandModel& hand);

enum class CollisionReason { kChecked, kAdjacent, kDefault, kAlways, kNever, kUser };
const char* CollisionReasonName(CollisionReason reason);  // "checked", "adjacent", ..., "user"

struct CollisionMatrixSettings {
  double tolerance = 0;  // m of sphere overlap above which two links collide
  double always_fraction = 0.95;
  int min_samples = 10000, batch = 1000, max_samples = 200000;
  uint64_t seed = 47;
  int version = 1;  // of this algorithm: a cached matrix made by another is recomputed
};

struct CollisionPair {
  int a = -1, b = -1;  // link indices, a < b
  CollisionReason reason = CollisionReason::kChecked;
  double fraction = 0;  // of the samples in which the pair collided (0 for adjacent/default)
  std::string note;     // an override's reason attribute, or "enabled by <file>"
};

struct CollisionMatrix {
  std::vector<CollisionPair> pairs;  // every pair of links with geometry, a < b, in link order
  int num_links = 0;
  int samples = 0;      // joint-space samples drawn
  int last_change = 0;  // the sample after which no pair changed class
  bool stable = false;  // last_change at most half of samples
  bool from_cache = false;
  double seconds = 0;         // to compute it (0 from the cache)
  std::string override_file;  // the --collisions file applied, if any

  // Rebuilds the pair lookup after `pairs` changed.
  void Index();
  // False for a link with itself, a link without geometry, and a disabled pair.
  bool Checked(int a, int b) const;
  const CollisionPair* Find(int a, int b) const;
  CollisionPair* Find(int a, int b);
  int Count(CollisionReason reason) const;
  // A hash of the classification (link names and reasons): what data sets record.
  std::string Hash(const HandModel& hand) const;

 private:
  std::vector<int> index_;  // a * num_links + b -> pairs index, -1 if none
};

// The matrix of `hand` with `spheres` (no cache, no override).
CollisionMatrix ComputeCollisionMatrix(const HandModel& hand, const HandCollision& spheres,
                                       const CollisionMatrixSettings& settings = {});

// The matrix synthesis and hand-info use: computed once and cached in
// CacheFolder()/collision_matrix/ keyed by the URDF's content, the loaded model (limits,
// couplings, the spheres) and the settings (a damaged cache file is recomputed), then the
// override file applied when one is given (ApplyCollisionOverride).
CollisionMatrix HandCollisionMatrix(const HandModel& hand, const std::string& override_file = "");

// Applies an SRDF (or a file of its <disable_collisions link1 link2 reason/> and
// <enable_collisions link1 link2/> elements only, under a <robot> root): disabled pairs get reason
// kUser, enabled ones are checked. Throws geomatch::Error naming the file and the problem for
// malformed XML, an unknown element or link, a link paired with itself, or enabling a pair
// with a link that has no geometry.
void ApplyCollisionOverride(const HandModel& hand, const std::filesystem::path& file,
                            CollisionMatrix* matrix);

// The checked pairs whose spheres overlap (by more than `tolerance`) at the link transforms T,
// with the overlap (m), deepest first.
struct PairOverlap {
  int a, b;
  double overlap;
};
std::vector<PairOverlap> CollidingPairs(const HandCollision& spheres, const CollisionMatrix& matrix,
                                        const std::vector<Eigen::Isometry3d>& T,
                                        double tolerance = 0);

}  // namespace geomatch
