#include "core/synth/finger_groups.h"

namespace geomatch::synth_detail {

bool IsDescendant(const HandModel& hand, int link, int ancestor) {
  for (int pj = hand.links()[link].parent_joint; pj >= 0;) {
    const int parent = hand.joints()[pj].parent_link;
    if (parent == ancestor) return true;
    pj = hand.links()[parent].parent_joint;
  }
  return false;
}

int FindFingers(const HandModel& hand, int palm, std::vector<int>* finger, std::vector<int>* depth) {
  const int n = static_cast<int>(hand.links().size());
  finger->assign(n, -1);
  depth->assign(n, 0);
  int fingers = 0;
  for (int l = 0; l < n; ++l) {  // topological order: parents first
    const int pj = hand.links()[l].parent_joint;
    if (pj < 0) continue;
    const Joint& j = hand.joints()[pj];
    const bool movable = j.Moves();
    if ((*finger)[j.parent_link] >= 0) {
      (*finger)[l] = (*finger)[j.parent_link];
      (*depth)[l] = (*depth)[j.parent_link] + (movable ? 1 : 0);
    } else if (movable && IsDescendant(hand, l, palm)) {
      (*finger)[l] = fingers++;
    }
  }
  return fingers;
}

}  // namespace geomatch::synth_detail
