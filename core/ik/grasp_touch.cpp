#include "core/ik/grasp_touch.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <vector>

#include "core/common/error.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

// kSurroundDirections unit vectors spread evenly over the sphere (a Fibonacci lattice).
constexpr int kSurroundDirections = 200;
const std::vector<Eigen::Vector3d>& SurroundDirections() {
  static const std::vector<Eigen::Vector3d> directions = [] {
    std::vector<Eigen::Vector3d> d;
    const double golden_angle = M_PI * (3 - std::sqrt(5.0));
    for (int i = 0; i < kSurroundDirections; ++i) {
      const double z = 1 - 2 * (i + 0.5) / kSurroundDirections, r = std::sqrt(1 - z * z);
      d.emplace_back(r * std::cos(i * golden_angle), r * std::sin(i * golden_angle), z);
    }
    return d;
  }();
  return directions;
}

}  // namespace

double SurroundScore(const std::vector<Eigen::Vector3d>& normals) {
  if (normals.empty()) return -1;
  double worst = 1;
  for (const Eigen::Vector3d& d : SurroundDirections()) {
    double best = -1;
    for (const Eigen::Vector3d& n : normals) best = std::max(best, n.dot(d));
    worst = std::min(worst, best);
  }
  return worst;
}

GraspTouch MeasureTouch(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                        const Eigen::VectorXd& q, double touch_distance) {
  const auto T = LinkTransforms(hand, q);
  GraspTouch t;
  std::array<bool, 6> faced{};
  std::vector<Eigen::Vector3d> near_normals;
  for (int i = 0; i < cloud.Size(); ++i) {
    Eigen::Vector3d normal;
    const double d = object.Signed(T[cloud.link[i]] * cloud.p_link.row(i).transpose(), &normal);
    t.max_penetration = std::max(t.max_penetration, -d);
    if (std::abs(d) < kSurroundDistance) near_normals.push_back(normal);
    if (std::abs(d) >= touch_distance) continue;
    ++t.points;
    for (int axis = 0; axis < 3; ++axis) {
      if (normal[axis] > 0.5) faced[2 * axis] = true;
      if (normal[axis] < -0.5) faced[2 * axis + 1] = true;
    }
  }
  t.directions = static_cast<int>(std::count(faced.begin(), faced.end(), true));
  t.surround = SurroundScore(near_normals);
  return t;
}

bool TouchesBetter(const GraspTouch& a, const GraspTouch& b, double max_penetration) {
  return std::make_tuple(a.max_penetration <= max_penetration, a.surround, a.directions, a.points) >
         std::make_tuple(b.max_penetration <= max_penetration, b.surround, b.directions, b.points);
}

TouchMeter::TouchMeter(const HandModel& hand, const SurfaceDistance& object)
    : hand_(hand), object_(object), cloud_(SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed)) {}

GraspTouch TouchMeter::Measure(const Eigen::VectorXd& q) const { return MeasureTouch(hand_, cloud_, object_, q); }

size_t TouchMeter::Best(const std::vector<Eigen::VectorXd>& poses, GraspTouch* touch) const {
  if (poses.empty()) throw Error("TouchMeter::Best needs at least one pose");
  std::vector<GraspTouch> touches;
  const size_t best = BestOfFirst(poses, {poses.size()}, &touches).front();
  if (touch) *touch = touches.front();
  return best;
}

std::vector<size_t> TouchMeter::BestOfFirst(const std::vector<Eigen::VectorXd>& poses, const std::vector<size_t>& ends,
                                            std::vector<GraspTouch>* touches) const {
  std::vector<size_t> out;
  if (touches) touches->clear();
  size_t best = 0, measured = 0;
  GraspTouch best_touch;
  for (size_t n : ends) {
    if (n < std::max<size_t>(measured, 1) || n > poses.size()) {
      throw Error("TouchMeter::BestOfFirst: the prefix lengths must ascend within 1.." + std::to_string(poses.size()));
    }
    for (; measured < n; ++measured) {
      const GraspTouch t = Measure(poses[measured]);
      if (measured == 0 || TouchesBetter(t, best_touch)) {
        best = measured;
        best_touch = t;
      }
    }
    out.push_back(best);
    if (touches) touches->push_back(best_touch);
  }
  return out;
}

}  // namespace geomatch
