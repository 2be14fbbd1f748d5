#pragma once
// What the shake test's world does with the contacts ODE finds and with ODE's per-step softness
// (core/sim internal; shake_world.cpp uses it).
#include <ode/ode.h>

#include <utility>
#include <vector>

namespace geomatch::sim_detail {

struct FoundContact {  // one contact of one ODE step, before it becomes a joint
  dContact contact;
  dBodyID object, hand;
};

// Keeps at most `cap` of each hand body's contacts (all when cap is 0): the deepest, then each
// next the one farthest from those kept, so the kept points span the patch where the link
// touches. What is kept is grouped by hand body, in the order the bodies first appear.
void CapContacts(std::vector<FoundContact>& found, int cap);

// ERP and CFM meant at step `meant_at`, as ODE needs them at step `dt` for the same spring
// (kp = ERP / (h CFM)) and damper (kd = (1 - ERP) / CFM); unchanged when the steps agree or
// `meant_at` is 0.
std::pair<double, double> SoftnessAtStep(double erp, double cfm, double meant_at, double dt);

}  // namespace geomatch::sim_detail
