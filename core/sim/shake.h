#pragma once
// The physics test of a grasp (docs/PROTOCOL.md, "Evaluation protocol" and "Gravity protocol"),
// the same steps whichever engine simulates them (core/sim/sim_world.h is the seam):
//   gate    a hand whose surface cloud starts more than 1 cm inside the object fails;
//   refine  hand points within 5 mm of the object move each contacted DOF 0.5 rad (0.5 of its
//           unit for sliders) in the direction that pushes them along their normals (one Adam
//           step, lr 0.5, on that objective), drive targets set there; wrist DOFs
//           (HandModel::WristDofs) stay, as the reference test optimises finger joints only;
//   world   the object a free rigid body at the origin of its mesh, the hand's root held
//           kinematically at the grasp's base pose, every DOF a hinge or slider driven towards
//           its target like a PD with a speed and effort cap, the hand not colliding with
//           itself and not under gravity;
//   paper's settle 200 steps of 1/60 s; then pushes along +x, -x, +y, -y, +z, -z, 50 steps each,
//           with a force of 0.5 m/s^2 times the object's mass; held when no push window moves
//           the object 2 cm or more;
//   gravity six trials from the grasp, each 100 steps under 9.8 m/s^2 along one axis direction;
//           held when hand and object still touch at the end of every trial.
// The numbers are in one table per protocol (core/sim/sim_options.cpp). Deterministic: a run
// depends only on its inputs.
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/sim/sim_assets.h"
#include "core/sim/sim_options.h"

namespace geomatch {

// One hand-object contact of a recorded frame, world frame.
struct FrameContact {
  Eigen::Vector3d point;   // m
  Eigen::Vector3d normal;  // unit, from the object towards the hand
  Eigen::Vector3d force;   // N: what the hand exerts on the object there
  int link = -1;           // the hand link (its body's first link) that touches
};

struct ShakeFrame {  // one protocol step of the recording
  double time;
  Eigen::Isometry3d object;               // object body pose (mesh frame) in the world
  std::vector<Eigen::Isometry3d> links;   // T_world_link for every link
  std::vector<FrameContact> contacts;     // after the step
};

// Why a grasp failed, in one word; ShakeResult::failure says it in a sentence.
enum class FailureCause { kNone, kPenetration, kPushLost, kTrialLost, kBlewUp, kError };
const char* FailureCauseName(FailureCause cause);  // "", "penetration", "push", "trial", "blow-up", "error"

struct ShakeResult {
  bool success = false;
  bool blew_up = false;
  std::string failure;                      // empty on success: "moved 3.1 cm along -x", ...
  FailureCause cause = FailureCause::kNone;
  int lost_at = -1;                         // the push or trial that lost it (0..5: +x, -x, ...)
  std::array<double, 6> displacement{};     // m, per push window (+x, -x, +y, -y, +z, -z)
  double settle_displacement = 0;           // m, during settling (kGenDexGrasp)
  double settle_rotation = 0;               // rad, how far the object turned during settling
  // kGravity: contact points between hand and object at the end of each trial (+x, -x, ... as
  // the pushes); `displacement` holds how far the object moved in each.
  std::array<int, 6> trial_contacts{};
  double initial_penetration = 0;           // m, deepest hand cloud point inside the object
  Eigen::Vector3d deepest_point = Eigen::Vector3d::Zero();  // world: where that point is
  int contacts_after_settle = 0;
  // The grasp once settled (the paper's test: after the settle; gravity: at the end of the
  // first trial): its contacts and the object's pose then, world frame. What the quality
  // measures (core/eval/grasp_quality.h) are computed from.
  std::vector<FrameContact> settled_contacts;
  Eigen::Isometry3d settled_object = Eigen::Isometry3d::Identity();
  Eigen::VectorXd refined_q;                // the drive targets (MultiDex layout)
  double seconds = 0;                       // wall time of the simulation
  std::string engine;                       // "ode", "mujoco"
  int engine_revision = 0;
  std::vector<ShakeFrame> frames;           // filled when recording
};

extern const char* const kPushNames[6];

// Runs the whole test for hand pose q (stages: the gate's penetration, the refinement, the
// world, settle, six pushes or six trials, the verdict) with options.engine. Throws
// geomatch::Error on a q of the wrong size or with non-finite values and on options that cannot
// be simulated; everything the physics does is reported in the result, never thrown.
ShakeResult RunShakeTest(const SimHand& hand, const SimObject& object, const Eigen::VectorXd& q,
                         const SimOptions& options = ProtocolOptions(Protocol::kGenDexGrasp),
                         bool record = false);

// The recorded frame nearest to time t (clamped to the recording); the result must hold frames.
const ShakeFrame& FrameAt(const ShakeResult& result, double t);
// What the protocol does at time t: "settle", "push +x", ..., "done"; for kGravity "gravity +x",
// ... (each trial restarts from the grasp; the recording plays them one after another).
std::string PhaseAt(const SimOptions& options, double t);
// Total protocol time in seconds (settle plus six pushes, or six trials).
double ProtocolDuration(const SimOptions& options);
// The recorded frames of push or trial k (0..5), for the object's trail during it.
std::pair<size_t, size_t> PhaseFrames(const ShakeResult& result, const SimOptions& options, int k);

// The refinement step alone (docs/PROTOCOL.md, "Contact-aware refinement"), q in MultiDex layout.
Eigen::VectorXd RefineGrasp(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                            const Eigen::VectorXd& q, const SimOptions& options);

// The hand cloud's points inside the object at pose q, with their depth (m), world frame: what
// the penetration gate measures.
struct PenetratingPoint {
  Eigen::Vector3d point;
  double depth;
};
std::vector<PenetratingPoint> PenetratingPoints(const SimHand& hand, const SurfaceDistance& object,
                                                const Eigen::VectorXd& q);

}  // namespace geomatch
