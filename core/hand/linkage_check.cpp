#include "core/hand/linkage_check.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "core/geometry/kd_tree.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

constexpr int kSurfacePoints = 4000;  // per link: ~1 mm apart on a finger-sized bar

// A link's surface sample (link frame), in a k-d tree.
struct LinkSurface {
  Points points;
  std::unique_ptr<KdTree> tree;
};

LinkSurface SampleLink(const HandModel& hand, int link) {
  TriMesh mesh;
  for (const Visual& v : hand.links()[link].visuals)
    Append(mesh, Transformed(v.mesh, v.T_link_visual));
  LinkSurface s;
  s.points = SampleSurface(mesh, kSurfacePoints, 100 + link).cloud.points;
  s.tree = std::make_unique<KdTree>(s.points);
  return s;
}

// Closest distance between the two sampled surfaces at link transforms T (to about the spacing).
double Gap(const LinkSurface& a, int la, const LinkSurface& b, int lb,
           const std::vector<Eigen::Isometry3d>& T) {
  const Eigen::Isometry3d T_b_a = T[lb].inverse() * T[la];
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < a.points.rows(); ++i) {
    double d2 = 0;
    b.tree->NearestOne(T_b_a * a.points.row(i).transpose(), &d2);
    best = std::min(best, d2);
  }
  return std::sqrt(best);
}

std::vector<int> JointsToRoot(const HandModel& hand, int link) {
  std::vector<int> joints;
  for (int l = link; l > 0; l = hand.joints()[hand.links()[l].parent_joint].parent_link) {
    joints.push_back(hand.links()[l].parent_joint);
  }
  return joints;
}

// True when a joint on the tree path between links a and b (the joints on one's way to the root
// and not on the other's) is coupled: a loop cut there is held closed by a mimic.
bool CoupledBetween(const HandModel& hand, int a, int b) {
  const std::vector<int> ja = JointsToRoot(hand, a), jb = JointsToRoot(hand, b);
  auto coupled_off = [&](const std::vector<int>& path, const std::vector<int>& other) {
    return std::any_of(path.begin(), path.end(), [&](int j) {
      return hand.joints()[j].Coupled() && std::find(other.begin(), other.end(), j) == other.end();
    });
  };
  return coupled_off(ja, jb) || coupled_off(jb, ja);
}

bool JoinedByOneJoint(const HandModel& hand, int a, int b) {
  auto parent = [&](int l) {
    return l > 0 ? hand.joints()[hand.links()[l].parent_joint].parent_link : -1;
  };
  return parent(a) == b || parent(b) == a;
}

}  // namespace

std::vector<Eigen::VectorXd> ClosingSweep(const HandModel& hand, int steps) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  std::vector<Eigen::VectorXd> out;
  for (int s = 0; s < steps; ++s) {
    const double f = steps > 1 ? static_cast<double>(s) / (steps - 1) : 0.0;
    out.push_back(lo + f * (hi - lo));
  }
  return out;
}

std::vector<LinkageGap> MeasureLinkages(const HandModel& hand, int steps) {
  const int n = static_cast<int>(hand.links().size());
  std::vector<std::pair<int, int>> candidates;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (hand.links()[a].visuals.empty() || hand.links()[b].visuals.empty()) continue;
      if (!JoinedByOneJoint(hand, a, b) && CoupledBetween(hand, a, b))
        candidates.emplace_back(a, b);
    }
  }
  if (candidates.empty()) return {};
  std::vector<std::unique_ptr<LinkSurface>> surfaces(n);
  auto surface = [&](int l) -> const LinkSurface& {
    if (!surfaces[l]) surfaces[l] = std::make_unique<LinkSurface>(SampleLink(hand, l));
    return *surfaces[l];
  };
  // Where the loop is closed: at rest, or in the pose the URDF was drawn in (every joint at 0,
  // within its limits), where an exported linkage is closed whatever its multipliers; with a
  // wrong multiplier it may already be open at rest.
  const auto T_rest = LinkTransforms(hand, RestPose(hand));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(hand.NumDof())
                                   .cwiseMax(hand.LowerLimits())
                                   .cwiseMin(hand.UpperLimits());
  const auto T_zero = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), zero));
  const std::vector<Eigen::VectorXd> sweep = ClosingSweep(hand, steps);
  std::vector<std::vector<Eigen::Isometry3d>> T_sweep;
  for (const Eigen::VectorXd& joints : sweep) {
    T_sweep.push_back(LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints)));
  }
  std::vector<LinkageGap> out;
  for (const auto& [a, b] : candidates) {
    LinkageGap g{a, b,
                 std::min(Gap(surface(a), a, surface(b), b, T_rest),
                          Gap(surface(a), a, surface(b), b, T_zero)),
                 0, 0};
    if (g.rest_gap > kLinkageTouch) continue;
    for (size_t s = 0; s < T_sweep.size(); ++s) {
      const double gap = Gap(surface(a), a, surface(b), b, T_sweep[s]);
      if (gap > g.max_gap) {
        g.max_gap = gap;
        g.at_fraction = steps > 1 ? static_cast<double>(s) / (steps - 1) : 0.0;
      }
    }
    out.push_back(g);
  }
  return out;
}

double LinkGapAt(const HandModel& hand, int a, int b, const Eigen::VectorXd& joints) {
  const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints));
  return Gap(SampleLink(hand, a), a, SampleLink(hand, b), b, T);
}

}  // namespace geomatch
