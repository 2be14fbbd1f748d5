#include "core/ik/grasp_touch.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "core/common/error.h"
#include "core/hand/kinematics.h"

namespace geomatch {

GraspTouch MeasureTouch(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                        const Eigen::VectorXd& q, double touch_distance) {
  const auto T = LinkTransforms(hand, q);
  GraspTouch t;
  std::array<bool, 6> faced{};
  for (int i = 0; i < cloud.Size(); ++i) {
    Eigen::Vector3d normal;
    const double d = object.Signed(T[cloud.link[i]] * cloud.p_link.row(i).transpose(), &normal);
    t.max_penetration = std::max(t.max_penetration, -d);
    if (std::abs(d) >= touch_distance) continue;
    ++t.points;
    for (int axis = 0; axis < 3; ++axis) {
      if (normal[axis] > 0.5) faced[2 * axis] = true;
      if (normal[axis] < -0.5) faced[2 * axis + 1] = true;
    }
  }
  t.directions = static_cast<int>(std::count(faced.begin(), faced.end(), true));
  return t;
}

bool TouchesBetter(const GraspTouch& a, const GraspTouch& b, double max_penetration) {
  return std::make_tuple(a.max_penetration <= max_penetration, a.directions, a.points) >
         std::make_tuple(b.max_penetration <= max_penetration, b.directions, b.points);
}

TouchMeter::TouchMeter(const HandModel& hand, const SurfaceDistance& object)
    : hand_(hand), object_(object), cloud_(SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed)) {}

GraspTouch TouchMeter::Measure(const Eigen::VectorXd& q) const { return MeasureTouch(hand_, cloud_, object_, q); }

size_t TouchMeter::Best(const std::vector<Eigen::VectorXd>& poses, GraspTouch* touch) const {
  if (poses.empty()) throw Error("TouchMeter::Best needs at least one pose");
  size_t best = 0;
  GraspTouch best_touch = Measure(poses[0]);
  for (size_t i = 1; i < poses.size(); ++i) {
    const GraspTouch t = Measure(poses[i]);
    if (TouchesBetter(t, best_touch)) {
      best = i;
      best_touch = t;
    }
  }
  if (touch) *touch = best_touch;
  return best;
}

}  // namespace geomatch
