#pragma once
// The physics test of a grasp (docs/PROTOCOL.md, "Evaluation protocol"), in ODE:
//   object  free rigid body (trimesh), density 10000, gravity off, linear damping 10/s,
//           angular damping 100/s, friction 10, at the origin of its mesh;
//   hand    links merged across fixed joints into rigid bodies of 0.5 kg (see kLinkMass in
//           shake_world.cpp: lighter ones leave QuickStep unconverged); collision geometry: spheres
//           sitting just inside each link's surface (ODE's sphere-trimesh collider is its most
//           robust one; convex-trimesh needs libccd-free preprocessing and is less stable);
//           the root held kinematically at its pose (infinitely stiff "virtual joints");
//           every DOF a hinge/slider driven like a PD (stiffness 400, damping 400, speed cap
//           0.8) through ODE's implicit joint motors, which stays stable with light links;
//   refine  hand points within 5 mm of the object move each contacted DOF 0.5 rad (0.5 of
//           its unit for sliders) in the direction that pushes them along their normals
//           (one Adam step, lr 0.5, on that objective), PD targets set there; wrist DOFs
//           (HandModel::WristDofs) stay, as the reference test optimises finger joints only;
//   settle  200 steps of 1/60 s; shake: +x, -x, +y, -y, +z, -z, 50 steps each, force
//           5000 V newton (0.5 m/s^2) on the object; success: every window moves the object
//           less than 2 cm; a hand that starts more than 1 cm inside the object fails too.
//           Each protocol step is split into `substeps` ODE steps.
// Deterministic: a run depends only on its inputs.
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/surface_distance.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/hand_model.h"

namespace geomatch {

// Changes when the test's verdicts can change for the same grasp; eval reports and synthesised
// data sets record it. 1: first version; 2: wrist DOFs left alone in the refinement; 3: 0.5 kg
// hand bodies (0.1 kg let QuickStep's light finger chains yield under the push).
inline constexpr int kShakeTestRevision = 3;

// Which physics test (docs/PROTOCOL.md, "Evaluation protocol" and "Gravity protocol"):
//   kGenDexGrasp  the paper's: settle, then six 0.5 m/s^2 pushes with friction 10 (above);
//   kGravity      after DexGraspNet's validator: six independent trials from the grasp, each
//                 with gravity 9.8 m/s^2 along one of +-x, +-y, +-z for 100 steps of 1/60 s,
//                 friction 3, object density 500, drives of stiffness 1000 and no damping, the
//                 hand not under gravity; held when hand and object still touch at the end of
//                 every trial (and the start passes the penetration gate).
enum class Protocol { kGenDexGrasp, kGravity };
const char* ProtocolName(Protocol protocol);  // "gendexgrasp", "gravity"
// Throws geomatch::Error naming the accepted names.
Protocol ParseProtocol(const std::string& name);

struct SimOptions {
  Protocol protocol = Protocol::kGenDexGrasp;
  double step = 1.0 / 60;          // protocol step (s)
  int substeps = 4;                // ODE steps per protocol step: dt = 1/240 s
  int solver_iterations = 40;      // QuickStep iterations
  // Of the contacts ODE finds between one hand sphere and the object (at most 4), the deepest
  // this many are kept: each is three rows of the solver's problem.
  int contacts_per_sphere = 4;
  // At most this many contacts per hand body and ODE step (0: all): the deepest, then each next
  // the farthest from those kept, so they span the patch where the link touches.
  int contacts_per_body = 0;
  // The ODE step (s) at which the world's and the contacts' ERP and CFM below are meant; at any
  // other step they are converted so that the spring and damper they stand for stay the same
  // (ODE's ERP and CFM are per step: kp = ERP / (h CFM), kd = (1 - ERP) / CFM). 0: at this
  // step. ProtocolOptions sets the protocol's own step, so a finer step is the same physics.
  double softness_step = 0;
  int settle_steps = 200;
  int push_steps = 50;
  double push_acceleration = 0.5;  // m/s^2 (force 5000 V at density 10000)
  double density = 10000;
  double linear_damping = 10, angular_damping = 100;  // 1/s
  double friction = 10;
  double stiffness = 400, damping = 400, max_speed = 0.8;
  double success_displacement = 0.02;  // m per window
  // A grasp whose hand starts deeper than this inside the object fails (deep interpenetration
  // gives meaningless contact forces).
  double max_initial_penetration = 0.01;
  bool refine = true;
  double refine_distance = 0.005;  // hand points this close to the object count as contacts
  double refine_step = 0.5;        // Adam lr: each contacted DOF moves this far
  // kGravity only: the gravity of each trial and the trial's length.
  double gravity = 9.8;            // m/s^2
  int trial_steps = 100;
};
// The options of a protocol: SimOptions{} for kGenDexGrasp; for kGravity its numbers (above),
// with 8 ODE substeps per 1/60 s step where the reference takes 2 (docs/PROTOCOL.md says why).
SimOptions ProtocolOptions(Protocol protocol);

// The hand's collision spheres, in link frames; built once per hand.
struct HandCollision {
  struct Sphere {
    int link;
    Eigen::Vector3d centre;  // link frame
    double radius;
  };
  std::vector<Sphere> spheres;
};
// About `spacing` metres between sphere centres on each link, at most `max_per_link` spheres.
HandCollision MakeHandCollision(const HandModel& hand, double spacing = 0.006, int max_per_link = 64);

// The object as the test needs it; built once per object, shared read-only between threads.
struct SimObject {
  std::string name;
  TriMesh mesh;
  double volume = 0;  // m^3
  std::shared_ptr<const SurfaceDistance> distance;
};
// Throws geomatch::Error if the mesh is not closed enough to have a positive volume.
SimObject MakeSimObject(const std::string& name, TriMesh mesh);

struct ShakeFrame {  // one protocol step of the recording
  double time;
  Eigen::Isometry3d object;               // object body pose (mesh frame) in the world
  std::vector<Eigen::Isometry3d> links;   // T_world_link for every link
};

struct ShakeResult {
  bool success = false;
  bool blew_up = false;
  std::string failure;                      // empty on success: "moved 3.1 cm along -x", ...
  std::array<double, 6> displacement{};     // m, per push window (+x, -x, +y, -y, +z, -z)
  double settle_displacement = 0;           // m, during settling (kGenDexGrasp)
  double settle_rotation = 0;               // rad, how far the object turned during settling
  // kGravity: contact points between hand and object at the end of each trial (+x, -x, ... as
  // the pushes); `displacement` holds how far the object moved in each.
  std::array<int, 6> trial_contacts{};
  double initial_penetration = 0;           // m, deepest hand cloud point inside the object
  int contacts_after_settle = 0;
  Eigen::VectorXd refined_q;                // the PD targets (MultiDex layout)
  double seconds = 0;                       // wall time of the simulation
  std::vector<ShakeFrame> frames;           // filled when recording
};

extern const char* const kPushNames[6];

// A hand ready for the test: its collision spheres and the cloud the penetration gate and the
// refinement use (kHandCloudSize points at rest, seed kHandCloudSeed). Built once per hand; it
// points at `hand`, which must outlive it.
struct SimHand {
  const HandModel* hand = nullptr;
  HandCollision collision;
  HandCloud cloud;
};
SimHand PrepareSimHand(const HandModel& hand);

// Runs the whole test for hand pose q (stages: the gate's penetration, the refinement, the
// world, settle, six pushes, the verdict). Throws geomatch::Error on a q of the wrong size or with
// non-finite values; everything the physics does is reported in the result, never thrown.
ShakeResult RunShakeTest(const HandModel& hand, const HandCollision& collision, const HandCloud& cloud,
                         const SimObject& object, const Eigen::VectorXd& q, const SimOptions& options = {},
                         bool record = false);
ShakeResult RunShakeTest(const SimHand& hand, const SimObject& object, const Eigen::VectorXd& q,
                         const SimOptions& options = {}, bool record = false);

// The recorded frame nearest to time t (clamped to the recording); the result must hold frames.
const ShakeFrame& FrameAt(const ShakeResult& result, double t);
// What the protocol does at time t: "settle", "push +x", ..., "done"; for kGravity "gravity +x",
// ... (each trial restarts from the grasp; the recording plays them one after another).
std::string PhaseAt(const SimOptions& options, double t);
// Total protocol time in seconds (settle plus six pushes).
double ProtocolDuration(const SimOptions& options);

// The refinement step alone (docs/PROTOCOL.md, "Contact-aware refinement"), q in MultiDex layout.
Eigen::VectorXd RefineGrasp(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                            const Eigen::VectorXd& q, const SimOptions& options = {});

}  // namespace geomatch
