#include "core/hand/keypoint_suggest.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/common/error.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

struct Finger {
  int tip_link;
  int base_joint;  // the joint where this finger's chain leaves the palm link
  Eigen::Vector3d tip;
  int tip_vertex;
  double lateral = 0;
};

using PointsByLink = std::map<int, std::vector<int>>;

constexpr double kTipTie = 0.003;        // m: fingertip points this close to the most distal one tie
constexpr double kLinkageTouch = 0.005;  // m: tip links this close are bars of one linkage
constexpr double kPalmFill = 0.01;       // m: palm keypoints either side of the palm centre

// Nearest ancestor link (excluding `link`) that received cloud points, or -1. Links with tiny
// geometry (the shadowhand's 1 mm thumb-base box) may get none and are skipped.
int GeometricParent(const HandModel& hand, const PointsByLink& by_link, int link) {
  while (link > 0) {
    link = hand.joints()[hand.links()[link].parent_joint].parent_link;
    if (by_link.count(link)) return link;
  }
  return -1;
}

// Tip links: sampled links that are no other sampled link's geometric parent (at least two).
std::vector<int> TipLinks(const HandModel& hand, const PointsByLink& by_link) {
  const int n = static_cast<int>(hand.links().size());
  std::vector<bool> is_parent(n, false);
  for (const auto& [l, pts] : by_link) {
    if (const int p = GeometricParent(hand, by_link, l); p >= 0) is_parent[p] = true;
  }
  std::vector<int> tips;
  for (const auto& [l, pts] : by_link) {
    if (!is_parent[l]) tips.push_back(l);
  }
  if (tips.size() < 2) {
    throw Error("hand '" + hand.name() + "': found " + std::to_string(tips.size()) +
                " fingertip link(s); suggestion needs at least two");
  }
  return tips;
}

// The palm: the deepest link that every finger hangs from (with surface points), so a forearm or
// wrist above it is not mistaken for the palm.
int PalmLink(const HandModel& hand, const PointsByLink& by_link, const std::vector<int>& tips) {
  const int n = static_cast<int>(hand.links().size());
  auto ancestors = [&](int link) {
    std::vector<bool> up(n, false);
    for (int l = link; l > 0;) {
      l = hand.joints()[hand.links()[l].parent_joint].parent_link;
      up[l] = true;
    }
    return up;
  };
  std::vector<bool> common = ancestors(tips[0]);
  for (int t : tips) {
    const std::vector<bool> up = ancestors(t);
    for (int l = 0; l < n; ++l) common[l] = common[l] && up[l];
  }
  int palm = 0;
  for (int l = 0; l < n; ++l) {
    if (common[l]) palm = l;  // topological order: the last common ancestor is the deepest
  }
  while (palm > 0 && !by_link.count(palm)) palm = hand.joints()[hand.links()[palm].parent_joint].parent_link;
  if (!by_link.count(palm)) throw Error("hand '" + hand.name() + "': the palm link has no surface points");

  return palm;
}

// Sorts the fingers along the principal spread of their tips across the approach direction
// (left to right), keeping at most kNumKeypoints spread evenly; returns that lateral axis.
Eigen::Vector3d SortAcross(const Eigen::Vector3d& approach, const Eigen::Vector3d& mean_tip, std::vector<Finger>* out) {
  std::vector<Finger>& fingers = *out;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - approach * approach.transpose();
  for (const Finger& f : fingers) {
    const Eigen::Vector3d d = across * (f.tip - mean_tip);
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d lateral = eig.eigenvectors().col(2);
  const bool use_y = std::abs(lateral.y()) > 0.1;
  if ((use_y ? lateral.y() : lateral.x()) < 0) lateral = -lateral;
  for (Finger& f : fingers) f.lateral = f.tip.dot(lateral);
  std::sort(fingers.begin(), fingers.end(), [](const Finger& a, const Finger& b) { return a.lateral < b.lateral; });
  if (fingers.size() > kNumKeypoints) {
    std::vector<Finger> spread;
    for (int k = 0; k < kNumKeypoints; ++k) spread.push_back(fingers[k * (fingers.size() - 1) / (kNumKeypoints - 1)]);
    fingers = spread;
  }

  return lateral;
}

// The tip keypoint is on the pad, not the corner: of the tip link's points that face the other
// fingers (normal within 45 degrees of the way to their tips' centroid), the most distal, ties
// within 3 mm going to the one nearest the plane through the fingertips' centroid along the
// finger (so mirror-image fingers get mirror-image points).
void PadTips(const HandModel& hand, const PointsByLink& by_link, const std::vector<Eigen::Isometry3d>& T,
             const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector3d>& normal,
             std::vector<Finger>* fingers) {
  Eigen::Vector3d tips_centroid = Eigen::Vector3d::Zero();
  for (const Finger& f : *fingers) tips_centroid += f.tip;
  tips_centroid /= static_cast<double>(fingers->size());
  for (Finger& f : *fingers) {
    const Eigen::Vector3d base = T[hand.joints()[f.base_joint].child_link].translation();
    const Eigen::Vector3d along = (f.tip - base).normalized();
    double reach = -1;
    for (int i : by_link.at(f.tip_link)) {
      const Eigen::Vector3d to_centre = tips_centroid - world[i];
      if (to_centre.norm() < 1e-9 || normal[i].dot(to_centre.normalized()) < std::cos(M_PI / 4)) continue;
      reach = std::max(reach, (world[i] - base).dot(along));
    }
    if (reach < 0) continue;  // nothing faces inwards: keep the farthest point
    const Eigen::Vector3d inward = (tips_centroid - f.tip - (tips_centroid - f.tip).dot(along) * along).normalized();
    const Eigen::Vector3d side = along.cross(inward);
    double best_side = std::numeric_limits<double>::infinity();
    for (int i : by_link.at(f.tip_link)) {
      const Eigen::Vector3d to_centre = tips_centroid - world[i];
      if (to_centre.norm() < 1e-9 || normal[i].dot(to_centre.normalized()) < std::cos(M_PI / 4)) continue;
      if ((world[i] - base).dot(along) < reach - kTipTie) continue;
      const double off = std::abs((world[i] - tips_centroid).dot(side));
      if (off < best_side) best_side = off, f.tip_vertex = i;
    }
    f.tip = world[f.tip_vertex];
  }
}

// Bars of one linkage are not fingers of their own: of two tip links that touch (points within
// kLinkageTouch) and hang below coupled joints (a four-bar's inner knuckle and the pad it meets),
// the one reaching less far from the palm is dropped.
void MergeLinkageTips(const HandModel& hand, const PointsByLink& by_link, const std::vector<Eigen::Vector3d>& world,
                      const Eigen::Vector3d& palm_centroid, std::vector<Finger>* fingers) {
  auto coupled_below = [&](int link) {
    for (int l = link; l > 0; l = hand.joints()[hand.links()[l].parent_joint].parent_link) {
      if (hand.joints()[hand.links()[l].parent_joint].Coupled()) return true;
    }
    return false;
  };
  auto reach = [&](const Finger& f) { return (f.tip - palm_centroid).norm(); };
  std::vector<bool> drop(fingers->size(), false);
  for (size_t a = 0; a < fingers->size(); ++a) {
    for (size_t b = a + 1; b < fingers->size(); ++b) {
      const Finger &fa = (*fingers)[a], &fb = (*fingers)[b];
      if (drop[a] || drop[b] || !(coupled_below(fa.tip_link) || coupled_below(fb.tip_link))) continue;
      double closest = std::numeric_limits<double>::infinity();
      for (int i : by_link.at(fa.tip_link)) {
        for (int j : by_link.at(fb.tip_link)) closest = std::min(closest, (world[i] - world[j]).norm());
      }
      if (closest < kLinkageTouch) drop[reach(fa) < reach(fb) ? a : b] = true;
    }
  }
  std::vector<Finger> kept;
  for (size_t f = 0; f < fingers->size(); ++f) {
    if (!drop[f]) kept.push_back((*fingers)[f]);
  }
  if (kept.size() >= 2) *fingers = kept;
}

}  // namespace

int NearestCloudVertex(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T_world_links,
                       const Eigen::Vector3d& p_world) {
  int best = -1;
  double best_d2 = 1e300;
  for (int i = 0; i < cloud.Size(); ++i) {
    const double d2 = (T_world_links[cloud.link[i]] * cloud.p_link.row(i).transpose() - p_world).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

// The pose the hand closes towards, where keypoints are judged: halfway from rest to whichever
// of the joint-limit corners (every joint at its lower limit, at its upper, or alternating) brings
// the points of the fingertip links closest together.
Eigen::VectorXd ClosingPose(const HandModel& hand, const HandCloud& cloud, const std::vector<int>& tips) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits(), rest = hand.RestJoints();
  std::vector<Eigen::VectorXd> corners = {lo, hi, lo, hi};
  for (int d = 1; d < hand.NumDof(); d += 2) std::swap(corners[2][d], corners[3][d]);
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd closing = rest;
  for (const Eigen::VectorXd& corner : corners) {
    const Eigen::VectorXd joints = 0.5 * (rest + corner);
    const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < cloud.Size(); ++i) {
      if (std::find(tips.begin(), tips.end(), cloud.link[i]) == tips.end()) continue;
      points.push_back(T[cloud.link[i]] * cloud.p_link.row(i).transpose());
      mean += points.back();
      ++n;
    }
    if (n == 0) continue;
    mean /= n;
    double spread = 0;
    for (const Eigen::Vector3d& p : points) spread += (p - mean).squaredNorm();
    if (spread / n < best) best = spread / n, closing = joints;
  }
  return MakePose(hand, Eigen::Isometry3d::Identity(), closing);
}

KeypointSet SuggestKeypoints(const HandModel& hand, const HandCloud& cloud) {
  PointsByLink by_link;
  for (int i = 0; i < cloud.Size(); ++i) by_link[cloud.link[i]].push_back(i);
  if (by_link.empty()) throw Error("hand '" + hand.name() + "' has no surface points to place keypoints on");
  const auto T = LinkTransforms(hand, ClosingPose(hand, cloud, TipLinks(hand, by_link)));
  std::vector<Eigen::Vector3d> world(cloud.Size()), normal(cloud.Size());
  for (int i = 0; i < cloud.Size(); ++i) {
    world[i] = T[cloud.link[i]] * cloud.p_link.row(i).transpose();
    normal[i] = T[cloud.link[i]].linear() * cloud.n_link.row(i).transpose();
  }

  const std::vector<int> tips = TipLinks(hand, by_link);
  const int palm = PalmLink(hand, by_link, tips);

  std::vector<Finger> fingers;
  for (int l : tips) {
    const std::vector<int>& pts = by_link[l];
    int joint = hand.links()[l].parent_joint;
    while (hand.joints()[joint].parent_link != palm && hand.joints()[joint].parent_link > 0) {
      joint = hand.links()[hand.joints()[joint].parent_link].parent_joint;
    }
    const Eigen::Vector3d base = T[hand.joints()[joint].child_link].translation();
    int tip = pts[0];
    for (int i : pts) {
      if ((world[i] - base).squaredNorm() > (world[tip] - base).squaredNorm()) tip = i;
    }
    fingers.push_back({l, joint, world[tip], tip});
  }
  PadTips(hand, by_link, T, world, normal, &fingers);

  Eigen::Vector3d palm_centroid = Eigen::Vector3d::Zero();
  for (int i : by_link[palm]) palm_centroid += world[i];
  palm_centroid /= static_cast<double>(by_link[palm].size());
  MergeLinkageTips(hand, by_link, world, palm_centroid, &fingers);
  Eigen::Vector3d mean_tip = Eigen::Vector3d::Zero();
  for (const Finger& f : fingers) mean_tip += f.tip;
  mean_tip /= static_cast<double>(fingers.size());
  const Eigen::Vector3d approach = (mean_tip - palm_centroid).normalized();
  const Eigen::Vector3d grasp_centre = 0.5 * (palm_centroid + mean_tip);

  const Eigen::Vector3d lateral = SortAcross(approach, mean_tip, &fingers);

  auto link_point = [&](int vertex) {
    return LinkPoint{hand.links()[cloud.link[vertex]].name, cloud.p_link.row(vertex).transpose()};
  };
  auto inner_vertex = [&](int link) {
    int best = by_link[link][0];
    for (int i : by_link[link]) {
      if ((world[i] - grasp_centre).squaredNorm() < (world[best] - grasp_centre).squaredNorm()) best = i;
    }
    return best;
  };

  KeypointSet set;
  set.hand = hand.name();
  std::vector<int> used;
  auto add = [&](int vertex) {
    if (static_cast<int>(set.keypoints.size()) >= kNumKeypoints) return;
    if (std::find(used.begin(), used.end(), vertex) != used.end()) return;
    used.push_back(vertex);
    set.keypoints.push_back(link_point(vertex));
  };
  for (const Finger& f : fingers) add(f.tip_vertex);
  const int palm_vertex = inner_vertex(palm);
  add(palm_vertex);
  for (const Finger& f : fingers) {
    if (const int p = GeometricParent(hand, by_link, f.tip_link); p >= 0 && p != palm) add(inner_vertex(p));
  }
  for (const Finger& f : fingers) add(inner_vertex(f.tip_link));
  for (const Finger& f : fingers) {
    const int p = GeometricParent(hand, by_link, f.tip_link);
    if (const int pp = p >= 0 ? GeometricParent(hand, by_link, p) : -1; pp >= 0 && pp != palm) add(inner_vertex(pp));
  }
  // Still short (e.g. a parallel-jaw gripper): palm points 1 cm either side of the palm centre,
  // across the closing direction, on the face towards the fingers.
  const Eigen::Vector3d side = approach.cross(lateral).normalized();
  for (const double offset : {kPalmFill, -kPalmFill}) {
    const Eigen::Vector3d want = world[palm_vertex] + offset * side;
    int best = by_link[palm][0];
    for (int i : by_link[palm]) {
      if (normal[i].dot(approach) > 0.5 && (world[i] - want).squaredNorm() < (world[best] - want).squaredNorm()) best = i;
    }
    add(best);
  }
  // Last resort: the palm's extremes across the hand, left first.
  std::vector<int> palm_points = by_link[palm];
  std::sort(palm_points.begin(), palm_points.end(),
            [&](int a, int b) { return world[a].dot(lateral) < world[b].dot(lateral); });
  add(palm_points.front());
  add(palm_points.back());
  if (static_cast<int>(set.keypoints.size()) < kNumKeypoints) {
    throw Error("hand '" + hand.name() + "': could only place " + std::to_string(set.keypoints.size()) +
                " distinct keypoints");
  }
  set.palm_center = link_point(palm_vertex);
  return set;
}

}  // namespace geomatch
