#include "core/synth/collision_matrix.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include "core/common/error.h"
#include "core/common/hash.h"
#include "core/common/rng.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

// A link's spheres and one sphere around them all (link frame), for a quick far-apart test.
struct LinkSpheres {
  std::vector<int> spheres;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
};

std::vector<LinkSpheres> GroupSpheres(const HandCollision& spheres, int num_links) {
  std::vector<LinkSpheres> out(num_links);
  for (int s = 0; s < static_cast<int>(spheres.spheres.size()); ++s)
    out[spheres.spheres[s].link].spheres.push_back(s);
  for (LinkSpheres& l : out) {
    if (l.spheres.empty()) continue;
    for (int s : l.spheres) l.centre += spheres.spheres[s].centre;
    l.centre /= static_cast<double>(l.spheres.size());
    for (int s : l.spheres) {
      l.radius = std::max(
          l.radius, (spheres.spheres[s].centre - l.centre).norm() + spheres.spheres[s].radius);
    }
  }
  return out;
}

// The deepest overlap of two links' spheres at T (negative: apart), or a value at most
// `threshold` when none can exceed it; with `first`, any overlap above `threshold` ends the search.
double LinkOverlap(const HandCollision& spheres, const std::vector<LinkSpheres>& by_link, int a,
                   int b, const std::vector<Eigen::Isometry3d>& T, double threshold,
                   bool first = true) {
  const LinkSpheres& la = by_link[a];
  const LinkSpheres& lb = by_link[b];
  const double bound = la.radius + lb.radius - (T[a] * la.centre - T[b] * lb.centre).norm();
  if (bound <= threshold) return bound;
  double deepest = -std::numeric_limits<double>::infinity();
  for (int i : la.spheres) {
    const auto& si = spheres.spheres[i];
    const Eigen::Vector3d xi = T[a] * si.centre;
    for (int j : lb.spheres) {
      const auto& sj = spheres.spheres[j];
      deepest = std::max(deepest, si.radius + sj.radius - (xi - T[b] * sj.centre).norm());
      if (first && deepest > threshold) return deepest;
    }
  }
  return deepest;
}

// Per link: its rigid body, links joined by fixed joints sharing one.
std::vector<int> Bodies(const HandModel& hand) {
  std::vector<int> body(hand.links().size(), 0);
  int next = 1;
  for (size_t l = 1; l < hand.links().size(); ++l) {
    const Joint& j = hand.joints()[hand.links()[l].parent_joint];
    body[l] = j.Moves() ? next++ : body[j.parent_link];
  }
  return body;
}

// adjacent[a][b]: the same body, or bodies joined by one joint once bodies without geometry pass
// their neighbours on (a breadth-first walk that only goes on through empty bodies).
std::vector<std::vector<bool>> Adjacency(const HandModel& hand) {
  const int n = static_cast<int>(hand.links().size());
  const std::vector<int> body = Bodies(hand);
  const int bodies = *std::max_element(body.begin(), body.end()) + 1;
  std::vector<bool> geometry(bodies, false);
  std::vector<std::vector<int>> neighbours(bodies);
  for (int l = 0; l < n; ++l) {
    if (!hand.links()[l].visuals.empty()) geometry[body[l]] = true;
    if (l == 0) continue;
    const int parent = body[hand.joints()[hand.links()[l].parent_joint].parent_link];
    if (parent != body[l]) {
      neighbours[parent].push_back(body[l]);
      neighbours[body[l]].push_back(parent);
    }
  }
  std::vector<std::vector<bool>> body_adjacent(bodies, std::vector<bool>(bodies, false));
  for (int start = 0; start < bodies; ++start) {
    body_adjacent[start][start] = true;
    std::vector<bool> seen(bodies, false);
    std::vector<int> queue = {start};
    seen[start] = true;
    for (size_t at = 0; at < queue.size(); ++at) {
      for (int next : neighbours[queue[at]]) {
        if (seen[next]) continue;
        seen[next] = true;
        body_adjacent[start][next] = true;
        if (!geometry[next]) queue.push_back(next);
      }
    }
  }
  std::vector<std::vector<bool>> adjacent(n, std::vector<bool>(n, false));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) adjacent[a][b] = body_adjacent[body[a]][body[b]];
  }
  return adjacent;
}

// The class a sampled pair has after `count` collisions in `n` samples.
CollisionReason SampledClass(int count, int n, double always_fraction) {
  if (count == 0) return CollisionReason::kNever;
  if (count >= always_fraction * n) return CollisionReason::kAlways;
  return CollisionReason::kChecked;
}

Eigen::VectorXd RandomJoints(const HandModel& hand, Rng& rng) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  Eigen::VectorXd v(hand.NumDof());
  for (int d = 0; d < hand.NumDof(); ++d) v[d] = lo[d] + rng.Uniform() * (hi[d] - lo[d]);
  return v;
}

}  // namespace

HandCollision MakeSelfCollisionSpheres(const HandModel& hand) {
  return MakeHandCollision(hand, kSelfSphereSpacing, kSelfSpheresPerLink);
}

const char* CollisionReasonName(CollisionReason reason) {
  switch (reason) {
    case CollisionReason::kChecked:
      return "checked";
    case CollisionReason::kAdjacent:
      return "adjacent";
    case CollisionReason::kDefault:
      return "default";
    case CollisionReason::kAlways:
      return "always";
    case CollisionReason::kNever:
      return "never";
    case CollisionReason::kUser:
      return "user";
  }
  return "?";
}

void CollisionMatrix::Index() {
  index_.assign(static_cast<size_t>(num_links) * num_links, -1);
  for (size_t i = 0; i < pairs.size(); ++i) {
    index_[pairs[i].a * num_links + pairs[i].b] = index_[pairs[i].b * num_links + pairs[i].a] =
        static_cast<int>(i);
  }
}

const CollisionPair* CollisionMatrix::Find(int a, int b) const {
  if (a < 0 || b < 0 || a >= num_links || b >= num_links || index_.empty()) return nullptr;
  const int i = index_[a * num_links + b];
  return i < 0 ? nullptr : &pairs[i];
}

CollisionPair* CollisionMatrix::Find(int a, int b) {
  return const_cast<CollisionPair*>(static_cast<const CollisionMatrix*>(this)->Find(a, b));
}

bool CollisionMatrix::Checked(int a, int b) const {
  const CollisionPair* p = Find(a, b);
  return p && p->reason == CollisionReason::kChecked;
}

int CollisionMatrix::Count(CollisionReason reason) const {
  return static_cast<int>(std::count_if(
      pairs.begin(), pairs.end(), [&](const CollisionPair& p) { return p.reason == reason; }));
}

std::string CollisionMatrix::Hash(const HandModel& hand) const {
  std::string text;
  for (const CollisionPair& p : pairs) {
    text += hand.links()[p.a].name + ' ' + hand.links()[p.b].name + ' ' +
            CollisionReasonName(p.reason) + '\n';
  }
  return HashText(text);
}

CollisionMatrix ComputeCollisionMatrix(const HandModel& hand, const HandCollision& spheres,
                                       const CollisionMatrixSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  CollisionMatrix m;
  m.num_links = static_cast<int>(hand.links().size());
  const std::vector<LinkSpheres> by_link = GroupSpheres(spheres, m.num_links);
  const auto adjacent = Adjacency(hand);
  const auto T_rest = LinkTransforms(hand, RestPose(hand));
  std::vector<int> sampled;  // indices into m.pairs of the pairs the samples decide
  for (int a = 0; a < m.num_links; ++a) {
    for (int b = a + 1; b < m.num_links; ++b) {
      if (by_link[a].spheres.empty() || by_link[b].spheres.empty()) continue;
      CollisionPair p{a, b, CollisionReason::kChecked, 0, ""};
      if (adjacent[a][b]) {
        p.reason = CollisionReason::kAdjacent;
      } else if (LinkOverlap(spheres, by_link, a, b, T_rest, settings.tolerance) >
                 settings.tolerance) {
        p.reason = CollisionReason::kDefault;
      } else {
        sampled.push_back(static_cast<int>(m.pairs.size()));
      }
      m.pairs.push_back(p);
    }
  }
  std::vector<int> count(sampled.size(), 0);
  std::vector<CollisionReason> last(sampled.size(), CollisionReason::kNever);
  Rng rng(settings.seed);
  int n = 0;
  while (n < settings.max_samples) {
    const auto T = LinkTransforms(
        hand, MakePose(hand, Eigen::Isometry3d::Identity(), RandomJoints(hand, rng)));
    ++n;
    for (size_t i = 0; i < sampled.size(); ++i) {
      const CollisionPair& p = m.pairs[sampled[i]];
      if (LinkOverlap(spheres, by_link, p.a, p.b, T, settings.tolerance) > settings.tolerance)
        ++count[i];
      const CollisionReason now = SampledClass(count[i], n, settings.always_fraction);
      if (now != last[i] && n > 1) m.last_change = n;
      last[i] = now;
    }
    // Stable: no pair changed class over the last half of the samples.
    if (n >= settings.min_samples && n % settings.batch == 0 && 2 * m.last_change <= n) {
      m.stable = true;
      break;
    }
  }
  m.samples = n;
  for (size_t i = 0; i < sampled.size(); ++i) {
    CollisionPair& p = m.pairs[sampled[i]];
    p.reason = last[i];
    p.fraction = static_cast<double>(count[i]) / n;
  }
  m.Index();
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

std::vector<PairOverlap> CollidingPairs(const HandCollision& spheres, const CollisionMatrix& matrix,
                                        const std::vector<Eigen::Isometry3d>& T, double tolerance) {
  const std::vector<LinkSpheres> by_link = GroupSpheres(spheres, matrix.num_links);
  std::vector<PairOverlap> out;
  for (const CollisionPair& p : matrix.pairs) {
    if (p.reason != CollisionReason::kChecked) continue;
    const double overlap = LinkOverlap(spheres, by_link, p.a, p.b, T, tolerance, /*first=*/false);
    if (overlap > tolerance) out.push_back({p.a, p.b, overlap});
  }
  std::sort(out.begin(), out.end(),
            [](const PairOverlap& x, const PairOverlap& y) { return x.overlap > y.overlap; });
  return out;
}

}  // namespace geomatch
