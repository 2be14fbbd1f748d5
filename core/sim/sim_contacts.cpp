#include "core/sim/sim_contacts.h"

#include <Eigen/Core>
#include <algorithm>
#include <limits>

namespace geomatch::sim_detail {

void CapContacts(std::vector<FoundContact>& found, int cap) {
  if (cap <= 0) return;
  // Grouped by hand body in the order the bodies first appear (never by address: the kept
  // contacts' order is the solver's row order, and a run must depend on its inputs alone).
  std::vector<std::pair<dBodyID, std::vector<size_t>>> groups;
  for (size_t i = 0; i < found.size(); ++i) {
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == found[i].hand; });
    if (it == groups.end()) it = groups.insert(groups.end(), {found[i].hand, {}});
    it->second.push_back(i);
  }
  std::vector<FoundContact> kept;
  for (const auto& [body, members] : groups) {
    const size_t n = members.size();
    if (static_cast<int>(n) <= cap) {
      for (size_t i : members) kept.push_back(found[i]);
      continue;
    }
    const auto pos = [&](size_t k) { return Eigen::Map<const Eigen::Vector3d>(found[members[k]].contact.geom.pos); };
    size_t deepest = 0;
    for (size_t k = 1; k < n; ++k) {
      if (found[members[k]].contact.geom.depth > found[members[deepest]].contact.geom.depth) deepest = k;
    }
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    for (size_t next = deepest, taken = 0; static_cast<int>(taken) < cap; ++taken) {
      kept.push_back(found[members[next]]);
      for (size_t k = 0; k < n; ++k) nearest[k] = std::min(nearest[k], (pos(k) - pos(next)).squaredNorm());
      next = static_cast<size_t>(std::max_element(nearest.begin(), nearest.end()) - nearest.begin());
    }
  }
  found.swap(kept);
}

std::pair<double, double> SoftnessAtStep(double erp, double cfm, double meant_at, double dt) {
  if (meant_at <= 0 || meant_at == dt) return {erp, cfm};
  const double kp = erp / (meant_at * cfm), kd = (1 - erp) / cfm;
  return {dt * kp / (dt * kp + kd), 1 / (dt * kp + kd)};
}

}  // namespace geomatch::sim_detail
