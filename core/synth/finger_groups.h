#pragma once
// A hand's contact groups for synthesis (core/synth internal): which links move together as one
// finger below the palm.
#include <vector>

#include "core/hand/hand_model.h"

namespace geomatch::synth_detail {

// True when `link` lies in the subtree of `ancestor` (itself excluded).
bool IsDescendant(const HandModel& hand, int link, int ancestor);
// Finger id per link: the subtree under the first movable joint below `palm`; -1 for the palm
// group. Depth: movable joints from the finger root down to the link, from 0. Returns the count.
int FindFingers(const HandModel& hand, int palm, std::vector<int>* finger, std::vector<int>* depth);

}  // namespace geomatch::synth_detail
