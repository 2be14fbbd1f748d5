#pragma once
// Closed linkages: a URDF models a four-bar (or any loop) as a tree whose mimic joints keep the
// loop closed, the bars touching where the loop was cut. When the multipliers or offsets are
// wrong the loop tears open as the hand closes. This finds the pairs of links that touch at
// rest or in the URDF's zero pose (where an exported loop is closed) with a coupled joint
// between them in the tree, and how far apart they get over the closing sweep.
#include <Eigen/Core>
#include <vector>

#include "core/hand/hand_model.h"

namespace geomatch {

// Links whose surfaces are this close at rest touch (the surface samples are ~1 mm apart).
inline constexpr double kLinkageTouch = 0.001;
// A touching pair that separates by more than this over the sweep is warned about (m).
inline constexpr double kLinkageTear = 0.002;

// Joint angles from open to closed: every actuated joint together from its lower limit (f = 0)
// to its upper (f = 1), at `steps` evenly spaced fractions.
std::vector<Eigen::VectorXd> ClosingSweep(const HandModel& hand, int steps);

struct LinkageGap {
  int a = -1, b = -1;      // link indices
  double rest_gap = 0;     // m: closest surfaces at rest or in the zero pose, the smaller
  double max_gap = 0;      // m: the largest gap over the sweep
  double at_fraction = 0;  // where on the sweep (0 lower .. 1 upper)
};

// Every pair of links, not joined by one joint, that touches (within kLinkageTouch) at rest or
// with every joint at 0 (clamped to its limits) and has a coupled joint on the tree path between
// them; the gap measured at `steps` sweep poses.
std::vector<LinkageGap> MeasureLinkages(const HandModel& hand, int steps = 21);

// The closest distance between the surfaces of links a and b at joint angles `joints` (to about
// 1 mm; for the sweep picture's labels).
double LinkGapAt(const HandModel& hand, int a, int b, const Eigen::VectorXd& joints);

}  // namespace geomatch
