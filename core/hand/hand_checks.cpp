#include "core/hand/hand_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "core/common/rng.h"
#include "core/geometry/kd_tree.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

constexpr int kSweepSteps = 21;       // all joints together from lower to upper, and crossed
constexpr int kRandomSamples = 300;   // uniform in the joint space, fixed seed
constexpr int kDensePoints = 3000;    // per fingertip link
constexpr int kSparsePoints = 300;
constexpr int kRefineRounds = 12;

std::string Mm(double m) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << 1000 * m << " mm";
  return s.str();
}

// Links with geometry below which no link has geometry.
std::vector<int> TipLinks(const HandModel& hand) {
  const int n = static_cast<int>(hand.links().size());
  std::vector<bool> has_geometry(n), geometry_below(n, false);
  for (int l = 0; l < n; ++l) has_geometry[l] = !hand.links()[l].visuals.empty();
  for (int l = n - 1; l > 0; --l) {  // children after parents: walk up from the leaves
    const int parent = hand.joints()[hand.links()[l].parent_joint].parent_link;
    if (has_geometry[l] || geometry_below[l]) geometry_below[parent] = true;
  }
  std::vector<int> tips;
  for (int l = 0; l < n; ++l) {
    if (has_geometry[l] && !geometry_below[l]) tips.push_back(l);
  }
  return tips;
}

// A tip link's surface: a dense sample in a k-d tree (gaps to it are good to about half its
// spacing, ~1 mm on a finger pad) and a sparse one to measure from, both in the link frame.
struct TipSurface {
  int link;
  std::unique_ptr<KdTree> dense;
  std::vector<Eigen::Vector3d> sparse;
};

TipSurface SampleTip(const HandModel& hand, int link) {
  TriMesh mesh;
  for (const Visual& v : hand.links()[link].visuals) Append(mesh, Transformed(v.mesh, v.T_link_visual));
  TipSurface tip{link, nullptr, {}};
  tip.dense = std::make_unique<KdTree>(SampleSurface(mesh, kDensePoints, 1).cloud.points);
  const Points sparse = SampleSurface(mesh, kSparsePoints, 2).cloud.points;
  for (int i = 0; i < sparse.rows(); ++i) tip.sparse.push_back(sparse.row(i).transpose());
  return tip;
}

// Closest distance between two tips' surfaces at the link transforms T.
double Gap(const TipSurface& a, const TipSurface& b, const std::vector<Eigen::Isometry3d>& T) {
  const Eigen::Isometry3d T_b_a = T[b.link].inverse() * T[a.link];
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : a.sparse) {
    double d2 = 0;
    b.dense->NearestOne(T_b_a * p, &d2);
    best = std::min(best, d2);
  }
  return std::sqrt(best);
}

// Pattern search from `joints` for the pose that minimises (sign +1) or maximises (sign -1) the
// gap of tips a and b: sampling alone misses the narrow corner of a many-DOF joint space.
double RefineGap(const HandModel& hand, const TipSurface& a, const TipSurface& b, Eigen::VectorXd joints, double sign) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  auto value = [&](const Eigen::VectorXd& j) {
    return sign * Gap(a, b, LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), j)));
  };
  double best = value(joints);
  Eigen::VectorXd step = 0.25 * (hi - lo);
  for (int round = 0; round < kRefineRounds; ++round) {
    bool improved = false;
    for (int d = 0; d < hand.NumDof(); ++d) {
      for (const double dir : {1.0, -1.0}) {
        Eigen::VectorXd trial = joints;
        trial[d] = std::clamp(joints[d] + dir * step[d], lo[d], hi[d]);
        if (trial[d] == joints[d]) continue;
        const double v = value(trial);
        if (v < best) {
          best = v;
          joints = trial;
          improved = true;
        }
      }
    }
    if (!improved) step *= 0.5;
  }
  return sign * best;
}

std::vector<Eigen::VectorXd> JointSamples(const HandModel& hand) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  std::vector<Eigen::VectorXd> samples;
  for (int s = 0; s < kSweepSteps; ++s) {
    const double f = static_cast<double>(s) / (kSweepSteps - 1);
    samples.push_back(lo + f * (hi - lo));
    // Every other joint the other way: grippers whose fingers close with opposite signs.
    Eigen::VectorXd crossed = samples.back();
    for (int d = 1; d < hand.NumDof(); d += 2) crossed[d] = hi[d] - f * (hi[d] - lo[d]);
    samples.push_back(crossed);
  }
  Rng rng(7);
  for (int s = 0; s < kRandomSamples; ++s) {
    Eigen::VectorXd v(hand.NumDof());
    for (int d = 0; d < hand.NumDof(); ++d) v[d] = lo[d] + rng.Uniform() * (hi[d] - lo[d]);
    samples.push_back(v);
  }
  return samples;
}

// Coupled joints that "mimic_limits": "follow" moves outside their own URDF limits.
void AddMimicLimitWarnings(const HandModel& hand, HandCheck* check) {
  for (const Joint& j : hand.joints()) {
    if (!j.Coupled() || (j.lower >= j.urdf_lower - 1e-12 && j.upper <= j.urdf_upper + 1e-12))
      continue;
    std::ostringstream w;
    w << "joint '" << j.name << "' follows '" << hand.joints()[hand.DofJoint(j.coupling.dof)].name
      << "' x " << j.coupling.multiplier << " over [" << j.lower << ", " << j.upper
      << "], outside its URDF limits [" << j.urdf_lower << ", " << j.urdf_upper
      << "]: the profile's \"mimic_limits\": \"follow\" ignores them (check the jaws with "
      << "hand-info --sweep)";
    check->warnings.push_back(w.str());
  }
}

// Closed linkages (core/hand/linkage_check.h), and a warning for each that tears open.
void AddLinkageWarnings(const HandModel& hand, HandCheck* check) {
  check->linkages = MeasureLinkages(hand);
  for (const LinkageGap& g : check->linkages) {
    if (g.max_gap <= kLinkageTear) continue;
    std::ostringstream w;
    w << "links '" << hand.links()[g.a].name << "' and '" << hand.links()[g.b].name
      << "' touch at rest or in the URDF's zero pose but separate by " << Mm(g.max_gap) << " at "
      << std::lround(100 * g.at_fraction)
      << "% of the way from the lower to the upper limits: if they close a linkage, its mimic "
         "multipliers or offsets are wrong (see hand-info --sweep)";
    check->warnings.push_back(w.str());
  }
}

}  // namespace

std::vector<std::vector<bool>> LinksMovedByDof(const HandModel& hand) {
  const int n = static_cast<int>(hand.links().size());
  std::vector<std::vector<bool>> moved(hand.NumDof(), std::vector<bool>(n, false));
  for (int l = 1; l < n; ++l) {
    for (int at = l; at > 0;) {
      const Joint& joint = hand.joints()[hand.links()[at].parent_joint];
      if (joint.dof >= 0) moved[joint.dof][l] = true;
      if (joint.Coupled() && joint.coupling.multiplier != 0) moved[joint.coupling.dof][l] = true;
      at = joint.parent_link;
    }
  }
  return moved;
}

HandCheck CheckHand(const HandModel& hand, const std::optional<KeypointSet>& keypoints) {
  HandCheck check;
  check.actuated = hand.NumDof();
  check.coupled = hand.NumCoupled();
  for (const Joint& j : hand.joints()) {
    if (j.dof >= 0 && (j.lower > j.urdf_lower || j.upper < j.urdf_upper)) {
      std::ostringstream w;
      w << "joint '" << j.name << "' is limited to [" << j.lower << ", " << j.upper << "] (URDF [" << j.urdf_lower << ", "
        << j.urdf_upper << "]) so that the joints that mimic it stay within their own limits";
      check.warnings.push_back(w.str());
    }
    if (!j.mimic.joint.empty() && j.dof >= 0) check.independent_mimics.push_back(j.dof);
  }
  AddMimicLimitWarnings(hand, &check);
  AddLinkageWarnings(hand, &check);
  const auto moved = LinksMovedByDof(hand);
  const std::vector<bool> wrist = hand.WristDofs();
  std::vector<int> keypoint_links;
  if (keypoints) {
    for (const LinkPoint& k : keypoints->keypoints) keypoint_links.push_back(hand.LinkIndex(k.link));
  }
  for (int d = 0; d < hand.NumDof(); ++d) {
    const std::string name = hand.joints()[hand.DofJoint(d)].name;
    bool geometry = false, keypoint = false;
    for (size_t l = 0; l < hand.links().size(); ++l) {
      if (!moved[d][l]) continue;
      geometry = geometry || !hand.links()[l].visuals.empty();
      keypoint = keypoint || std::find(keypoint_links.begin(), keypoint_links.end(), static_cast<int>(l)) != keypoint_links.end();
    }
    if (!geometry) {
      check.warnings.push_back("joint '" + name + "' moves no link with geometry: it can never touch anything (make it "
                               "fixed, or give the links below it visuals)");
    } else if (keypoints && !keypoint && !wrist[d]) {
      check.warnings.push_back("joint '" + name + "' moves no keypoint: IK and prediction can never close it (put a "
                               "keypoint on a link below it)");
    }
  }
  check.tips = TipLinks(hand);
  if (check.tips.size() < 2) {
    check.min_aperture_m = check.max_aperture_m = std::numeric_limits<double>::quiet_NaN();
    check.warnings.push_back("the hand has " + std::to_string(check.tips.size()) +
                             " fingertip link(s): it needs two that move apart to grasp");
    return check;
  }
  std::vector<TipSurface> tips;
  for (int t : check.tips) tips.push_back(SampleTip(hand, t));
  // The gap of every pair of tips over the samples; the pair whose gap changes most is the one
  // the hand closes with (ties, as in a parallelogram linkage, go to the narrower).
  const std::vector<Eigen::VectorXd> samples = JointSamples(hand);
  std::vector<std::vector<Eigen::Isometry3d>> transforms;
  for (const Eigen::VectorXd& joints : samples) {
    transforms.push_back(LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints)));
  }
  double best_range = -1;
  for (size_t a = 0; a < tips.size(); ++a) {
    for (size_t b = a + 1; b < tips.size(); ++b) {
      double lo = std::numeric_limits<double>::infinity(), hi = 0;
      size_t at_lo = 0, at_hi = 0;
      for (size_t s = 0; s < transforms.size(); ++s) {
        const double g = Gap(tips[a], tips[b], transforms[s]);
        if (g < lo) lo = g, at_lo = s;
        if (g > hi) hi = g, at_hi = s;
      }
      lo = RefineGap(hand, tips[a], tips[b], samples[at_lo], 1);
      hi = RefineGap(hand, tips[a], tips[b], samples[at_hi], -1);
      const double range = hi - lo;
      const bool better = range > best_range + 1e-3 || (range > best_range - 1e-3 && lo < check.min_aperture_m);
      if (best_range < 0 || better) {
        best_range = std::max(best_range, range);
        check.min_aperture_m = lo;
        check.max_aperture_m = hi;
        check.aperture_links = {tips[a].link, tips[b].link};
      }
    }
  }
  if (check.min_aperture_m > kWarnMinAperture) {
    check.warnings.push_back("the fingertips never come closer than " + Mm(check.min_aperture_m) +
                             ": nothing thinner can be pinched (check the joint limits, and which sign closes the hand)");
  }
  if (check.max_aperture_m - check.min_aperture_m < 0.005) {
    check.warnings.push_back("the fingertips open by only " + Mm(check.max_aperture_m - check.min_aperture_m) +
                             " over the joint limits: the hand can hardly close on anything");
  }
  return check;
}

}  // namespace geomatch
