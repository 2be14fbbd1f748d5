#pragma once
// The ODE world of one shake test (core/sim internal; RunShakeTest in shake_test.cpp drives it):
// the object as a free trimesh body, the hand as rigid bodies joined by PD-driven hinges and
// sliders with its root held kinematically, and one protocol step at a time. The numbers are in
// docs/PROTOCOL.md, "Evaluation protocol".
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/sim/shake_test.h"

namespace geomatch::sim_detail {


// EnsureOde() is in core/sim/ode_util.h.

class ShakeWorld {
 public:
  // T0: the hand's link transforms at q; the drives aim at `targets` (the refined q). Frames go
  // to `frames` when it is not null, one per protocol step.
  ShakeWorld(const HandModel& hand, const HandCollision& collision, const SimObject& object,
             const std::vector<Eigen::Isometry3d>& T0, const Eigen::VectorXd& q, const Eigen::VectorXd& targets,
             const SimOptions& options, std::vector<ShakeFrame>* frames);
  ~ShakeWorld();
  ShakeWorld(const ShakeWorld&) = delete;
  ShakeWorld& operator=(const ShakeWorld&) = delete;

  // One protocol step (options.substeps ODE steps) with `force` (N, world) on the object; false
  // when the simulation blew up.
  bool Step(const Eigen::Vector3d& force);
  // World gravity on the object (the hand bodies ignore gravity), m/s^2.
  void SetGravity(const Eigen::Vector3d& gravity);
  Eigen::Vector3d ObjectPosition() const;  // of the object body (its centre of mass), world
  double ObjectTurn() const;               // rad: the object's rotation since the start
  Eigen::Vector3d StartPosition() const;   // the same before the first step
  double ObjectMass() const;               // kg
  int contacts() const;                    // contact points found in the last ODE step

 private:
  bool StepOrThrow(const Eigen::Vector3d& force);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geomatch::sim_detail
