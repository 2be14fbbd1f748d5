#pragma once
// How a hand pose touches an object, from geometry alone (no physics): for choosing among
// candidate grasps before the shake test. A grasp holds when the hand touches the object on
// every side it can be pushed to. Measured on the real hands (160 predicted grasps, held-out
// objects): poses whose touching points face all six push directions of the shake test
// (+-x, +-y, +-z) held 79% of the time, five 33%, four or fewer 17%, over 1 cm deep 0%.
// Six axes are a coarse test, though: a hand faces all six with a few points near the corners
// of the object's sides. `surround` asks the same question for 200 directions over the sphere,
// as a number rather than a count. Choosing by it raised GeoMatch (8 chains) from 36 to 43 and
// random contacts (8 tries) from 44 to 52 of 80 grasps on the validation objects.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "core/geometry/surface_distance.h"
#include "core/hand/hand_cloud.h"

namespace geomatch {

struct GraspTouch {
  int points = 0;                // hand cloud points within `touch_distance` of the surface (either side)
  int directions = 0;            // of +-x, +-y, +-z: those some touching point's outward object normal
                                 // leans into (cosine > 0.5), i.e. sides the hand would stop the object
  double max_penetration = 0;    // metres, deepest hand cloud point inside the object
  // How well the hand surrounds the object: over push directions d spread over the sphere, the
  // smallest of the largest n . d among hand points within `kSurroundDistance` of the surface
  // (n their outward object normal). Above 0, the hand would stop the object whichever way it
  // went; -1 when nothing is that near.
  double surround = -1;
};

constexpr double kTouchDistance = 0.005;  // the shake test's refinement radius (docs/PROTOCOL.md)
constexpr double kTouchMaxPenetration = 0.01;  // deeper starts fail the shake test outright
constexpr double kSurroundDistance = 0.01;     // how near a point counts for `surround`

GraspTouch MeasureTouch(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                        const Eigen::VectorXd& q, double touch_distance = kTouchDistance);

// The smallest, over directions d spread evenly over the sphere, of the largest n . d among
// `normals` (-1 for none): above 0 when the normals face every way, about 0.58 for the six axes.
double SurroundScore(const std::vector<Eigen::Vector3d>& normals);

// Whether `a` is the better grasp: not deeper than `max_penetration` in the object first, then
// the larger `surround`, then more push directions stopped, then more touching points. Ties are
// not better.
bool TouchesBetter(const GraspTouch& a, const GraspTouch& b, double max_penetration = kTouchMaxPenetration);

// One hand against one object, with the hand cloud the network uses (kHandCloudSize points,
// kHandCloudSeed) sampled once: what predict --candidates and baseline --candidates choose by.
class TouchMeter {
 public:
  TouchMeter(const HandModel& hand, const SurfaceDistance& object);
  GraspTouch Measure(const Eigen::VectorXd& q) const;
  // The index of the best-touching pose (the first of equals; `poses` must not be empty);
  // `touch`, if given, gets its measure.
  size_t Best(const std::vector<Eigen::VectorXd>& poses, GraspTouch* touch = nullptr) const;
  // For each n of `ends` (ascending, each within 1..poses.size()), the index Best would return
  // among the first n poses alone, measuring every pose once; `touches`, if given, gets the chosen
  // poses' measures.
  std::vector<size_t> BestOfFirst(const std::vector<Eigen::VectorXd>& poses, const std::vector<size_t>& ends,
                                  std::vector<GraspTouch>* touches = nullptr) const;

 private:
  const HandModel& hand_;
  const SurfaceDistance& object_;
  HandCloud cloud_;
};

}  // namespace geomatch
