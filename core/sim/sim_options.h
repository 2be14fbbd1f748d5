#pragma once
// What a physics test of a grasp is, as data: the protocol (the paper's pushes or DexGraspNet's
// gravity trials), the engine that runs it (ODE or MuJoCo), and every number of both in one
// struct. ProtocolOptions() fills it from the one table per protocol in sim_options.cpp
// (docs/PROTOCOL.md, "Evaluation protocol", "Gravity protocol" and "The MuJoCo engine").
// Units are SI: seconds, metres, kilograms, newtons (newton metres for hinges).
#include <string>
#include <vector>

namespace geomatch {

// Changes when the test's verdicts can change for the same grasp under ODE; eval reports and
// synthesised data sets record it. 1: first version; 2: wrist DOFs left alone in the
// refinement; 3: 0.5 kg hand bodies (0.1 kg let QuickStep's light finger chains yield).
inline constexpr int kShakeTestRevision = 3;
// The MuJoCo engine's own revision (reports record it as shake_test_engine_revision).
inline constexpr int kMujocoEngineRevision = 1;

// Which physics test:
//   kGenDexGrasp  the paper's: settle, then six 0.5 m/s^2 pushes along +-x, +-y, +-z with
//                 friction 10; held when no push window moves the object 2 cm or more;
//   kGravity      after DexGraspNet's validator: six independent trials from the grasp, each
//                 with gravity 9.8 m/s^2 along one of +-x, +-y, +-z for 100 steps of 1/60 s,
//                 friction 3; held when hand and object still touch at the end of every trial.
// Both fail a hand that starts more than 1 cm inside the object.
enum class Protocol { kGenDexGrasp, kGravity };
const char* ProtocolName(Protocol protocol);  // "gendexgrasp", "gravity"
// Throws geomatch::Error naming the accepted names.
Protocol ParseProtocol(const std::string& name);

// Which engine runs the protocol (core/sim/sim_world.h is the seam).
enum class Engine { kOde, kMujoco };
const char* EngineName(Engine engine);  // "ode", "mujoco"
Engine ParseEngine(const std::string& name);
// The engine's own revision: kShakeTestRevision for ODE, kMujocoEngineRevision for MuJoCo.
int EngineRevision(Engine engine);

// How the MuJoCo engine collides the hand: the convex hull of each link's meshes, or the
// spheres the ODE engine uses.
enum class HandGeometry { kLinkHulls, kSpheres };

// MuJoCo's own numbers (mjOption and the model's defaults); docs/PROTOCOL.md, "The MuJoCo
// engine", gives each one's reason and sensitivity.
struct MujocoSettings {
  double timestep{};              // s
  int iterations{};               // constraint solver iterations per step
  int noslip_iterations{};
  double impratio{};              // frictional-to-normal impedance ratio (elliptic cones)
  bool elliptic_cones{};
  bool multi_ccd{};               // several contact points per convex pair
  double solref_timeconst{}, solref_dampratio{};  // contact softness (s, 1)
  double solimp_dmin{}, solimp_dmax{}, solimp_width{};  // contact impedance (1, 1, m)
  double margin{};                // m: contacts are made this far before touching
  HandGeometry hand_geometry{};
  double coupling_timeconst{};    // s: softness of the mimic joints' equality constraints
  // N m s/rad (N s/m): the least joint damping of a drive (MuJoCo has no speed cap, and an
  // undamped drive, the gravity protocol's, rings for ever).
  double min_drive_damping{};
  double armature{};  // kg m^2 (kg for sliders) added to every hand joint's inertia
  // At most this many vertices per convex hull (the link hulls' and the object pieces'): the
  // farthest-apart hull vertices (0: all).
  int max_hull_vertices{};
  int solver{};       // mjtSolver: 0 PGS, 1 CG, 2 Newton
  int jacobian{};     // mjtJacobian: 0 dense, 1 sparse, 2 auto
  double tolerance{};  // the solver's early-exit tolerance
};

struct SimOptions {
  Protocol protocol{};
  Engine engine{};
  double step{};                 // protocol step (s): the unit of settle, push and trial lengths
  int settle_steps{};            // kGenDexGrasp: steps before the pushes
  int push_steps{};              // kGenDexGrasp: steps per push window
  double push_acceleration{};    // m/s^2 of the push force (force = acceleration x mass)
  double success_displacement{};  // m per push window
  double gravity{};              // kGravity: m/s^2 of each trial's gravity
  int trial_steps{};             // kGravity: steps per trial
  double density{};              // kg/m^3 of the object
  double linear_damping{}, angular_damping{};  // 1/s on the object's velocity
  double friction{};             // Coulomb coefficient between hand and object
  double stiffness{}, damping{};  // drive gains: N m/rad and N m s/rad (N/m, N s/m for sliders)
  double max_speed{};            // rad/s (m/s) the drives may run at
  double max_drive_effort{};     // N m (N): the most one drive may exert
  double link_mass{};            // kg of each rigid hand body (not the URDFs' inertials)
  double link_inertia_radius{};  // m: the inertia of a sphere this size, of that mass
  // A grasp whose hand starts deeper than this inside the object fails (deep interpenetration
  // gives meaningless contact forces).
  double max_initial_penetration{};
  // A blow-up: the object faster than this (m/s) or this far (m) from its start.
  double blow_up_speed{}, blow_up_distance{};
  // kGravity: an object this far (m) from its start and touching nothing has fallen out.
  double gone_distance{};
  bool refine{};                 // the contact-aware refinement before the test
  double refine_distance{};      // hand points this close to the object count as contacts
  double refine_step{};          // Adam lr: each contacted DOF moves this far

  // ODE only.
  int substeps{};                // ODE steps per protocol step
  int solver_iterations{};       // QuickStep iterations
  // Of the contacts ODE finds between one hand sphere and the object (at most 4), the deepest
  // this many are kept: each is three rows of the solver's problem.
  int contacts_per_sphere{};
  // At most this many contacts per hand body and ODE step (0: all): the deepest, then each next
  // the farthest from those kept, so they span the patch where the link touches.
  int contacts_per_body{};
  // The ODE step (s) at which the world's and the contacts' ERP and CFM are meant; at any other
  // step they are converted so that the spring and damper they stand for stay the same (ODE's
  // ERP and CFM are per step: kp = ERP / (h CFM), kd = (1 - ERP) / CFM). 0: at this step.
  // The tables set the protocol's own ODE step, so a finer step is the same physics.
  double softness_step{};
  double erp{}, cfm{};                  // the world's (joint limits, hinges), meant at softness_step
  double contact_erp{}, contact_cfm{};  // the contacts', meant at softness_step
  double surface_layer{};               // m of penetration ODE allows before correcting
  double max_correcting_speed{};        // m/s: how fast ODE may separate penetrating geoms
  // A coupled joint's motor is a linkage, not an actuator: strong enough that contact never
  // moves it off its coupling, bounded so a wedged linkage cannot blow the world up (N m, N).
  double max_coupling_effort{};

  MujocoSettings mujoco;  // MuJoCo only
};

// The options of a protocol run by an engine, from the protocol's table.
SimOptions ProtocolOptions(Protocol protocol, Engine engine = Engine::kOde);
// Throws geomatch::Error when a number cannot be simulated (a step, count or mass not positive).
void CheckOptions(const SimOptions& options);

// Sets one number by its name, e.g. "friction", "substeps", "mujoco.impratio",
// "mujoco.hand_geometry" (0 hulls, 1 spheres), for sensitivity studies (shake-bench --set).
// Throws geomatch::Error naming the known keys for an unknown one, or for a value that is not a
// number.
void SetOption(SimOptions& options, const std::string& key, const std::string& value);
std::vector<std::string> OptionKeys();
// Every number of `options` as "key=value" text (17 digits), in OptionKeys' order: a key for
// anything made from all of them (the MuJoCo engine's compiled models).
std::string OptionsText(const SimOptions& options);

// The same physics at a step `factor` times finer (a step study's reference): the engine's step
// divided by `factor`, everything the protocol measures in its own steps unchanged.
SimOptions Finer(const SimOptions& options, int factor);

}  // namespace geomatch
