#pragma once
// ODE set-up and small conversions shared by the shake test's world (core/sim internal).
#include <ode/ode.h>

#include <Eigen/Geometry>
#include <stdexcept>

namespace geomatch::sim_detail {

// Initialises ODE once per process (its messages silenced, its internal assertions thrown as
// OdeFault instead of aborting) and its data for the calling thread.
void EnsureOde();

// An ODE internal assertion, thrown by the handler EnsureOde installs.
struct OdeFault : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Eigen::Isometry3d BodyPose(dBodyID body);
void SetBodyPose(dBodyID body, const Eigen::Isometry3d& T);

}  // namespace geomatch::sim_detail
