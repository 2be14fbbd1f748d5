#include "core/sim/sim_options.h"

#include <cmath>
#include <sstream>

#include "core/common/error.h"

namespace geomatch {
namespace {

// MuJoCo's numbers for both protocols (docs/PROTOCOL.md, "The MuJoCo engine", gives the step
// study and the sensitivity of each).
constexpr MujocoSettings kMujoco{
    .timestep = 1.0 / 240,  // the ODE engine's step
    .iterations = 50,
    .noslip_iterations = 0,
    .impratio = 1,
    .elliptic_cones = true,  // friction 10 makes pyramidal cones' rows ill-conditioned
    .multi_ccd = true,       // a flat pad on a flat face is a patch, not one point
    // Contacts as springs of 20 ms time constant, critically damped: at 10 ms (2.4 steps) the
    // verdicts moved with the step.
    .solref_timeconst = 0.02,
    .solref_dampratio = 1,
    .solimp_dmin = 0.95,
    .solimp_dmax = 0.99,
    .solimp_width = 0.001,
    .margin = 0,
    .hand_geometry = HandGeometry::kLinkHulls,
    .coupling_timeconst = 0.01,
    .min_drive_damping = 100,
    // Rotor inertia on every hand joint: without it a 0.5 kg link's drive (400 N m/rad) rings at
    // about one step's period, and a quarter of the paper's verdicts moved with the step.
    .armature = 0.01,
    .max_hull_vertices = 0,
    .solver = 2,
    .jacobian = 2,
    .tolerance = 1e-8,
};

// The paper's test (GenDexGrasp's Isaac Gym test as coded; docs/PROTOCOL.md, "Evaluation
// protocol"), every number of it and of the engines' discretisation.
constexpr SimOptions kGenDexGraspTable{
    .protocol = Protocol::kGenDexGrasp,
    .engine = Engine::kOde,
    .step = 1.0 / 60,
    .settle_steps = 200,
    .push_steps = 50,
    .push_acceleration = 0.5,  // force 5000 V at density 10000
    .success_displacement = 0.02,
    .gravity = 0,
    .trial_steps = 0,
    .density = 10000,
    .linear_damping = 10,
    .angular_damping = 100,
    .friction = 10,
    .stiffness = 400,
    .damping = 400,
    .max_speed = 0.8,
    .max_drive_effort = 10,
    // Gravity is off, so what the hand holds does not depend on the mass, but how well
    // QuickStep solves the chain does: at 0.1 kg, 1/240 s steps left chains of light links
    // yielding under the push (revision 3).
    .link_mass = 0.5,
    .link_inertia_radius = 0.03,
    .max_initial_penetration = 0.01,
    .blow_up_speed = 10,
    .blow_up_distance = 1,
    .gone_distance = 0.05,
    .refine = true,
    .refine_distance = 0.005,
    .refine_step = 0.5,
    .substeps = 4,  // dt = 1/240 s
    .solver_iterations = 40,
    .contacts_per_sphere = 4,
    .contacts_per_body = 0,
    .softness_step = 1.0 / 240,
    .erp = 0.2,
    .cfm = 1e-6,
    .contact_erp = 0.2,
    .contact_cfm = 1e-5,
    .surface_layer = 0.0005,
    .max_correcting_speed = 0.2,
    .max_coupling_effort = 1000,
    .mujoco = kMujoco,
};

// DexGraspNet's validator as coded (docs/PROTOCOL.md, "Gravity protocol"), with 8 ODE substeps
// per 1/60 s step where the reference takes 2 (the reference's 2 flip 12 of 48 verdicts against
// 16 substeps).
constexpr SimOptions kGravityTable{
    .protocol = Protocol::kGravity,
    .engine = Engine::kOde,
    .step = 1.0 / 60,
    .settle_steps = 0,
    .push_steps = 0,
    .push_acceleration = 0,
    .success_displacement = 0.02,
    .gravity = 9.8,
    .trial_steps = 100,
    .density = 500,
    .linear_damping = 0,
    .angular_damping = 0,
    .friction = 3,
    .stiffness = 1000,
    .damping = 0,
    .max_speed = 0.8,
    .max_drive_effort = 10,
    .link_mass = 0.5,
    .link_inertia_radius = 0.03,
    .max_initial_penetration = 0.01,
    .blow_up_speed = 10,
    .blow_up_distance = 1,
    .gone_distance = 0.05,
    .refine = true,
    .refine_distance = 0.005,
    .refine_step = 0.5,
    .substeps = 8,
    .solver_iterations = 40,
    .contacts_per_sphere = 4,
    .contacts_per_body = 0,
    .softness_step = 1.0 / 480,
    .erp = 0.2,
    .cfm = 1e-6,
    .contact_erp = 0.2,
    .contact_cfm = 1e-5,
    .surface_layer = 0.0005,
    .max_correcting_speed = 0.2,
    .max_coupling_effort = 1000,
    .mujoco = kMujoco,
};

}  // namespace

const char* ProtocolName(Protocol protocol) { return protocol == Protocol::kGravity ? "gravity" : "gendexgrasp"; }

Protocol ParseProtocol(const std::string& name) {
  if (name == "gendexgrasp") return Protocol::kGenDexGrasp;
  if (name == "gravity") return Protocol::kGravity;
  throw Error("unknown protocol '" + name + "' (known: gendexgrasp, gravity)");
}

const char* EngineName(Engine engine) { return engine == Engine::kMujoco ? "mujoco" : "ode"; }

Engine ParseEngine(const std::string& name) {
  if (name == "ode") return Engine::kOde;
  if (name == "mujoco") return Engine::kMujoco;
  throw Error("unknown engine '" + name + "' (known: ode, mujoco)");
}

int EngineRevision(Engine engine) { return engine == Engine::kMujoco ? kMujocoEngineRevision : kShakeTestRevision; }

SimOptions ProtocolOptions(Protocol protocol, Engine engine) {
  SimOptions o = protocol == Protocol::kGravity ? kGravityTable : kGenDexGraspTable;
  o.engine = engine;
  return o;
}

void CheckOptions(const SimOptions& o) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw Error(std::string("physics options: ") + what + " must be positive");
  };
  positive(o.step, "the protocol step");
  positive(o.link_mass, "the hand bodies' mass");
  positive(o.density, "the object's density");
  if (o.protocol == Protocol::kGravity) {
    positive(o.trial_steps, "the trial length");
  } else {
    positive(o.push_steps, "the push length");
  }
  if (o.engine == Engine::kOde) {
    positive(o.substeps, "the ODE substeps");
    positive(o.solver_iterations, "the ODE solver iterations");
  } else {
    positive(o.mujoco.timestep, "MuJoCo's timestep");
    positive(o.mujoco.iterations, "MuJoCo's solver iterations");
    const double per_step = o.step / o.mujoco.timestep;
    if (std::abs(per_step - std::round(per_step)) > 1e-6) {
      throw Error("physics options: MuJoCo's timestep must divide the protocol step");
    }
  }
}

namespace {

// Every number SetOption can set, by name.
struct OptionField {
  const char* key;
  double* (*d)(SimOptions&);
  int* (*i)(SimOptions&);
  bool* (*b)(SimOptions&);
};
#define GM_D(name, member) {name, [](SimOptions& o) { return &o.member; }, nullptr, nullptr}
#define GM_I(name, member) {name, nullptr, [](SimOptions& o) { return &o.member; }, nullptr}
#define GM_B(name, member) {name, nullptr, nullptr, [](SimOptions& o) { return &o.member; }}
const OptionField kFields[] = {
    GM_D("step", step), GM_I("settle_steps", settle_steps), GM_I("push_steps", push_steps),
    GM_D("push_acceleration", push_acceleration), GM_D("success_displacement", success_displacement),
    GM_D("gravity", gravity), GM_I("trial_steps", trial_steps), GM_D("density", density),
    GM_D("linear_damping", linear_damping), GM_D("angular_damping", angular_damping), GM_D("friction", friction),
    GM_D("stiffness", stiffness), GM_D("damping", damping), GM_D("max_speed", max_speed),
    GM_D("max_drive_effort", max_drive_effort), GM_D("link_mass", link_mass),
    GM_D("link_inertia_radius", link_inertia_radius), GM_D("max_initial_penetration", max_initial_penetration),
    GM_B("refine", refine), GM_D("refine_distance", refine_distance), GM_D("refine_step", refine_step),
    GM_I("substeps", substeps), GM_I("solver_iterations", solver_iterations),
    GM_I("contacts_per_sphere", contacts_per_sphere), GM_I("contacts_per_body", contacts_per_body),
    GM_D("erp", erp), GM_D("cfm", cfm), GM_D("contact_erp", contact_erp), GM_D("contact_cfm", contact_cfm),
    GM_D("mujoco.timestep", mujoco.timestep), GM_I("mujoco.iterations", mujoco.iterations),
    GM_I("mujoco.noslip_iterations", mujoco.noslip_iterations), GM_D("mujoco.impratio", mujoco.impratio),
    GM_B("mujoco.elliptic_cones", mujoco.elliptic_cones), GM_B("mujoco.multi_ccd", mujoco.multi_ccd),
    GM_D("mujoco.solref_timeconst", mujoco.solref_timeconst), GM_D("mujoco.solref_dampratio", mujoco.solref_dampratio),
    GM_D("mujoco.solimp_dmin", mujoco.solimp_dmin), GM_D("mujoco.solimp_dmax", mujoco.solimp_dmax),
    GM_D("mujoco.solimp_width", mujoco.solimp_width), GM_D("mujoco.margin", mujoco.margin),
    GM_D("mujoco.coupling_timeconst", mujoco.coupling_timeconst),
    GM_D("mujoco.min_drive_damping", mujoco.min_drive_damping), GM_D("mujoco.armature", mujoco.armature),
    GM_I("mujoco.max_hull_vertices", mujoco.max_hull_vertices), GM_I("mujoco.solver", mujoco.solver), GM_I("mujoco.jacobian", mujoco.jacobian),
    GM_D("mujoco.tolerance", mujoco.tolerance),
};
#undef GM_D
#undef GM_I
#undef GM_B

}  // namespace

std::vector<std::string> OptionKeys() {
  std::vector<std::string> keys;
  for (const OptionField& f : kFields) keys.push_back(f.key);
  keys.push_back("mujoco.hand_geometry");
  return keys;
}

std::string OptionsText(const SimOptions& options) {
  SimOptions o = options;  // the fields' accessors take a mutable SimOptions
  std::ostringstream text;
  text.precision(17);
  text << "protocol=" << ProtocolName(o.protocol) << " engine=" << EngineName(o.engine)
       << " mujoco.hand_geometry=" << static_cast<int>(o.mujoco.hand_geometry);
  for (const OptionField& f : kFields) {
    text << ' ' << f.key << '=';
    if (f.d) text << *f.d(o);
    if (f.i) text << *f.i(o);
    if (f.b) text << *f.b(o);
  }
  return text.str();
}

void SetOption(SimOptions& o, const std::string& key, const std::string& value) {
  double v = 0;
  size_t used = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(v)) throw Error("physics option " + key + ": '" + value + "' is not a number");
  if (key == "mujoco.hand_geometry") {
    o.mujoco.hand_geometry = v != 0 ? HandGeometry::kSpheres : HandGeometry::kLinkHulls;
    return;
  }
  for (const OptionField& f : kFields) {
    if (key != f.key) continue;
    if (f.d) *f.d(o) = v;
    if (f.i) *f.i(o) = static_cast<int>(std::lround(v));
    if (f.b) *f.b(o) = v != 0;
    return;
  }
  std::string known;
  for (const std::string& k : OptionKeys()) known += (known.empty() ? "" : ", ") + k;
  throw Error("unknown physics option '" + key + "' (known: " + known + ")");
}

SimOptions Finer(const SimOptions& options, int factor) {
  if (factor < 1) throw Error("a finer step needs a factor of at least 1");
  SimOptions o = options;
  o.substeps *= factor;
  o.mujoco.timestep /= factor;
  return o;
}

}  // namespace geomatch
