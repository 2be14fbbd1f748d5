#pragma once
// ODE set-up and small conversions shared by the shake test's world (core/sim internal).
#include <ode/ode.h>

#include <Eigen/Geometry>
#include <stdexcept>

#include "core/hand/hand_model.h"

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

// One hinge or slider of the hand and how it is driven (ode_world.cpp).
struct DofDrive {
  dJointID joint;
  bool slider;
  double start;   // joint value at creation (ODE measures from there)
  double target;  // PD target
  // A coupled joint follows drive `follows` (an actuated joint's): value = multiplier * that
  // value + offset. -1 for an actuated joint.
  int follows = -1;
  double multiplier = 1, offset = 0;
  const Joint* model = nullptr;  // the hand's joint
};
double DriveValue(const DofDrive& d);  // rad or m, from the joint's value at creation
double DriveRate(const DofDrive& d);
// The joint's motor: run at `speed` with at most `effort` (N m, or N for a slider).
void SetMotor(const DofDrive& d, double speed, double effort);

}  // namespace geomatch::sim_detail
