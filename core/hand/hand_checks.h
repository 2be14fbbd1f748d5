#pragma once
// What a person needs to know about a hand before annotating it (geomatch hand-info): its
// actuated and coupled joints, how narrow and how wide its fingertips can close, and the joints
// that can never matter. Each finding that needs action is a one-line warning naming the joint.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/hand/hand_model.h"
#include "core/hand/keypoints.h"
#include "core/hand/linkage_check.h"

namespace geomatch {

struct HandCheck {
  int actuated = 0;
  int coupled = 0;
  // Actuated joints that the URDF makes mimic joints but the profile keeps independent (the data
  // set's hands: their poses hold every joint).
  std::vector<int> independent_mimics;
  // Fingertip links: links with geometry below which no link has geometry.
  std::vector<int> tips;
  // Aperture: the gap (closest surface points, to about 1 mm) between the two fingertip links
  // the hand closes with, the pair whose gap changes most; its minimum and maximum over a sweep
  // of the joint space. NaN with fewer than two tips.
  double min_aperture_m = 0, max_aperture_m = 0;
  std::pair<int, int> aperture_links{-1, -1};
  // Links that touch at rest or in the zero pose across a coupled joint (a closed linkage) and
  // their largest gap as the hand closes; a gap over kLinkageTear is warned about.
  std::vector<LinkageGap> linkages;
  std::vector<std::string> warnings;
};

// Narrowest opening above which hand-info warns that the fingertips never meet (m).
inline constexpr double kWarnMinAperture = 0.01;

// `keypoints`, when given, adds the check that every finger joint moves some keypoint.
HandCheck CheckHand(const HandModel& hand, const std::optional<KeypointSet>& keypoints);

// Per actuated joint: the links that move when only it moves (through its coupled joints too).
std::vector<std::vector<bool>> LinksMovedByDof(const HandModel& hand);

}  // namespace geomatch
