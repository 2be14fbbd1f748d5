#pragma once
// The seam between a physics protocol and the engine that simulates it (core/sim internal;
// RunShakeTest in shake.cpp drives a world through the protocol's steps, whichever engine made
// it). A world holds one grasp: the object free, the hand's root where the grasp puts it, every
// DOF driven to its target. MuJoCo's split of a model (what is simulated) from its data (the
// state) is the pattern: the engine builds the world from plain inputs, the protocol steps it.
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/sim/shake.h"

namespace geomatch::sim_detail {

class SimWorld {
 public:
  virtual ~SimWorld() = default;
  // One protocol step with `force` (N, world) on the object; false when the simulation blew up.
  virtual bool Step(const Eigen::Vector3d& force) = 0;
  // Gravity on the object (the hand bodies ignore gravity), m/s^2, world.
  virtual void SetGravity(const Eigen::Vector3d& gravity) = 0;
  virtual Eigen::Vector3d ObjectPosition() const = 0;  // of its centre of mass, world
  virtual Eigen::Vector3d StartPosition() const = 0;   // the same before the first step
  virtual double ObjectTurn() const = 0;               // rad: its rotation since the start
  virtual double ObjectMass() const = 0;               // kg
  virtual int contacts() const = 0;                    // hand-object contact points now
  // Those contacts, world frame (forces only when the world records frames).
  virtual std::vector<FrameContact> ContactsNow() const = 0;
  virtual Eigen::Isometry3d ObjectPose() const = 0;    // of the mesh frame, world
};

// What an engine builds a world from. T0: the hand's link transforms at q; the drives aim at
// `targets` (the refined q, MultiDex layout). Frames go to `frames` when it is not null, one per
// protocol step (with the contacts and their forces).
struct WorldInputs {
  const SimHand& hand;
  const SimObject& object;
  const std::vector<Eigen::Isometry3d>& T0;
  const Eigen::VectorXd& q;
  const Eigen::VectorXd& targets;
  const SimOptions& options;
  std::vector<ShakeFrame>* frames;
};

std::unique_ptr<SimWorld> MakeOdeWorld(const WorldInputs& in);
// Throws geomatch::Error when this build has no MuJoCo.
std::unique_ptr<SimWorld> MakeMujocoWorld(const WorldInputs& in);

}  // namespace geomatch::sim_detail
