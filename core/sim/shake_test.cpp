#include "core/sim/shake_test.h"

#include <ode/ode.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "core/common/error.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"

namespace geomatch {

const char* const kPushNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

namespace {

// kg per rigid hand body, not the URDFs' inertials (they range from 1 g to 1 kg). Gravity is off,
// so what the hand holds does not depend on it, but how well QuickStep solves the chain does: at
// 0.1 kg, 1/240 s steps left chains of light links yielding under the push (of 53 sampled grasps
// of the five hands, 13 failed that hold with 1/1920 s steps). At 0.5 kg all 53 verdicts match
// the 1/1920 s ones, at the cost of the 1/240 s steps.
constexpr double kLinkMass = 0.5;
constexpr double kLinkInertiaRadius = 0.03;  // m: inertia of a finger whose mass sits ~3 cm out
constexpr double kMaxDriveEffort = 10;       // N m (N for sliders): what one drive may exert
constexpr double kMaxCorrectingSpeed = 0.2;  // m/s: how fast ODE may separate penetrating geoms
constexpr double kBlowUpSpeed = 10;          // m/s
constexpr double kBlowUpDistance = 1.0;      // m

void EnsureOde() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

Eigen::Isometry3d BodyPose(dBodyID body) {
  const dReal* p = dBodyGetPosition(body);
  const dReal* q = dBodyGetQuaternion(body);  // w, x, y, z
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  return T;
}

void SetBodyPose(dBodyID body, const Eigen::Isometry3d& T) {
  dBodySetPosition(body, T.translation().x(), T.translation().y(), T.translation().z());
  const Eigen::Quaterniond q(T.linear());
  const dQuaternion dq = {q.w(), q.x(), q.y(), q.z()};
  dBodySetQuaternion(body, dq);
}

// Owns one ODE world for one test; destroyed on every path out.
class World {
 public:
  World() {
    world = dWorldCreate();
    hand_space = dSimpleSpaceCreate(nullptr);
    contacts = dJointGroupCreate(0);
    mesh_data = dGeomTriMeshDataCreate();
  }
  ~World() {
    dJointGroupDestroy(contacts);
    if (object_geom) dGeomDestroy(object_geom);
    dSpaceDestroy(hand_space);  // destroys the spheres it holds (cleanup mode on by default)
    dGeomTriMeshDataDestroy(mesh_data);
    dWorldDestroy(world);
  }
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  dWorldID world;
  dSpaceID hand_space;
  dJointGroupID contacts;
  dTriMeshDataID mesh_data;
  dGeomID object_geom = nullptr;
  dBodyID object_body = nullptr;
  std::vector<double> vertices;
  std::vector<dTriIndex> indices;
  dSurfaceParameters surface{};
  int contact_count = 0;
};

void NearCallback(void* data, dGeomID a, dGeomID b) {
  auto* w = static_cast<World*>(data);
  constexpr int kMax = 4;
  dContact contact[kMax];
  const int n = dCollide(a, b, kMax, &contact[0].geom, sizeof(dContact));
  for (int i = 0; i < n; ++i) {
    contact[i].surface = w->surface;
    const dJointID j = dJointCreateContact(w->world, w->contacts, &contact[i]);
    dJointAttach(j, dGeomGetBody(a), dGeomGetBody(b));
  }
  w->contact_count += n;
}

struct DofDrive {
  dJointID joint;
  bool slider;
  double start;   // joint value at creation (ODE measures from there)
  double target;  // PD target
};

double DriveValue(const DofDrive& d) {
  return d.start + (d.slider ? dJointGetSliderPosition(d.joint) : dJointGetHingeAngle(d.joint));
}

}  // namespace

HandCollision MakeHandCollision(const HandModel& hand, double spacing, int max_per_link) {
  HandCollision out;
  for (int l = 0; l < static_cast<int>(hand.links().size()); ++l) {
    TriMesh mesh;
    for (const Visual& v : hand.links()[l].visuals) Append(mesh, Transformed(v.mesh, v.T_link_visual));
    if (mesh.NumFaces() == 0) continue;
    const double area = SurfaceArea(mesh);
    const int count = std::clamp(static_cast<int>(std::ceil(area / (spacing * spacing))), 4, max_per_link);
    // Even coverage: farthest-point subsample of a dense area-weighted sample.
    const PointCloud dense = SampleSurface(mesh, 16 * count, 1000 + l).cloud;
    std::vector<int> chosen = {0};
    Eigen::VectorXd nearest = (dense.points.rowwise() - dense.points.row(0)).rowwise().squaredNorm();
    while (static_cast<int>(chosen.size()) < count) {
      int next = 0;
      nearest.maxCoeff(&next);
      chosen.push_back(next);
      nearest = nearest.cwiseMin((dense.points.rowwise() - dense.points.row(next)).rowwise().squaredNorm());
    }
    // Radius from the spacing actually achieved; centres sit one radius inside the surface, so
    // the sphere touches the surface at the sample point and stays inside a flat face.
    const double achieved = std::sqrt(area / count);
    const double radius = std::clamp(0.6 * achieved, 0.002, 0.008);
    for (int i : chosen) {
      const Eigen::Vector3d p = dense.points.row(i).transpose(), n = dense.normals.row(i).transpose();
      out.spheres.push_back({l, p - radius * n, radius});
    }
  }
  if (out.spheres.empty()) throw Error("hand '" + hand.name() + "' has no geometry to collide with");
  return out;
}

SimObject MakeSimObject(const std::string& name, TriMesh mesh) {
  SimObject o;
  o.name = name;
  o.volume = SignedVolume(mesh);
  if (!(o.volume > 1e-9)) {
    throw Error("object '" + name + "' has no enclosed volume (" + std::to_string(o.volume) +
                " m^3): the physics test needs a closed, outward-facing mesh");
  }
  o.distance = std::make_shared<SurfaceDistance>(mesh);
  o.mesh = std::move(mesh);
  return o;
}

const ShakeFrame& FrameAt(const ShakeResult& result, double t) {
  if (result.frames.empty()) throw Error("the shake test was not recorded");
  const auto& f = result.frames;
  auto it = std::lower_bound(f.begin(), f.end(), t, [](const ShakeFrame& a, double v) { return a.time < v; });
  if (it == f.end()) return f.back();
  if (it != f.begin() && t - std::prev(it)->time < it->time - t) --it;
  return *it;
}

std::string PhaseAt(const SimOptions& o, double t) {
  const int step = static_cast<int>(std::floor(t / o.step + 1e-9));
  if (step < o.settle_steps) return "settle";
  const int push = (step - o.settle_steps) / std::max(1, o.push_steps);
  if (push >= 6) return "done";
  return std::string("push ") + kPushNames[push];
}

double ProtocolDuration(const SimOptions& o) { return (o.settle_steps + 6 * o.push_steps) * o.step; }

Eigen::VectorXd RefineGrasp(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                            const Eigen::VectorXd& q, const SimOptions& options) {
  const auto T = LinkTransforms(hand, q);
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(hand.NumDof());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, hand.NumDof());
  for (int i = 0; i < cloud.Size(); ++i) {
    const Eigen::Isometry3d& Tl = T[cloud.link[i]];
    const Eigen::Vector3d p = Tl * cloud.p_link.row(i).transpose();
    if (std::abs(object.Signed(p)) >= options.refine_distance) continue;
    const Eigen::Vector3d n = Tl.linear() * cloud.n_link.row(i).transpose();
    JointJacobian(hand, T, cloud.link[i], p, J);
    gradient += J.transpose() * n;  // d/dq of sum n . p: moving p along n lowers the objective
  }
  // Adam's first step is lr * g / (|g| + eps) per coordinate: a full lr step wherever g != 0.
  // The wrist stays where IK put it, as in the reference test (it optimises the finger joints
  // only): a 0.5 rad wrist turn would swing the whole hand through the object.
  Eigen::VectorXd refined = q;
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  const std::vector<bool> wrist = hand.WristDofs();
  for (int d = 0; d < hand.NumDof(); ++d) {
    const double g = gradient[d];
    if (wrist[d] || std::abs(g) < 1e-9) continue;
    refined[kPoseJoints + d] = std::clamp(q[kPoseJoints + d] + options.refine_step * g / (std::abs(g) + 1e-8), lo[d], hi[d]);
  }
  return refined;
}

ShakeResult RunShakeTest(const HandModel& hand, const HandCollision& collision, const HandCloud& cloud,
                         const SimObject& object, const Eigen::VectorXd& q, const SimOptions& o, bool record) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto T0 = LinkTransforms(hand, q);  // validates q
  EnsureOde();
  ShakeResult result;
  for (int i = 0; i < cloud.Size(); ++i) {
    const Eigen::Vector3d p = T0[cloud.link[i]] * cloud.p_link.row(i).transpose();
    result.initial_penetration = std::max(result.initial_penetration, -object.distance->Signed(p));
  }
  result.refined_q = o.refine ? RefineGrasp(hand, cloud, *object.distance, q, o) : q;

  // QuickStep reorders constraints with ODE's process-wide generator: reseed it so a run
  // depends only on its inputs (and run tests in parallel as processes, not threads).
  dRandSetSeed(0);
  World w;
  const double dt = o.step / o.substeps;
  dWorldSetGravity(w.world, 0, 0, 0);
  dWorldSetERP(w.world, 0.2);
  dWorldSetCFM(w.world, 1e-6);
  dWorldSetQuickStepNumIterations(w.world, o.solver_iterations);
  dWorldSetContactMaxCorrectingVel(w.world, kMaxCorrectingSpeed);
  dWorldSetContactSurfaceLayer(w.world, 0.0005);
  dWorldSetAutoDisableFlag(w.world, 0);
  w.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
  w.surface.mu = o.friction;
  w.surface.soft_erp = 0.2;
  w.surface.soft_cfm = 1e-5;

  // Object: trimesh body with its centre of mass at the body origin.
  const TriMesh& mesh = object.mesh;
  w.vertices.resize(3 * mesh.vertices.rows());
  for (int v = 0; v < mesh.vertices.rows(); ++v) {
    for (int k = 0; k < 3; ++k) w.vertices[3 * v + k] = mesh.vertices(v, k);
  }
  w.indices.resize(3 * mesh.faces.rows());
  for (int f = 0; f < mesh.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) w.indices[3 * f + k] = static_cast<dTriIndex>(mesh.faces(f, k));
  }
  dGeomTriMeshDataBuildDouble(w.mesh_data, w.vertices.data(), 3 * sizeof(double), static_cast<int>(mesh.vertices.rows()),
                              w.indices.data(), static_cast<int>(w.indices.size()), 3 * sizeof(dTriIndex));
  w.object_geom = dCreateTriMesh(nullptr, w.mesh_data, nullptr, nullptr, nullptr);
  dMass mass;
  dMassSetTrimesh(&mass, o.density, w.object_geom);
  const Eigen::Vector3d com(mass.c[0], mass.c[1], mass.c[2]);
  dMassTranslate(&mass, -com.x(), -com.y(), -com.z());
  if (!dMassCheck(&mass)) {
    throw Error("object '" + object.name + "' has invalid mass properties (is the mesh closed and outward-facing?)");
  }
  w.object_body = dBodyCreate(w.world);
  dBodySetMass(w.object_body, &mass);
  dGeomSetBody(w.object_geom, w.object_body);
  dGeomSetOffsetPosition(w.object_geom, -com.x(), -com.y(), -com.z());
  dBodySetPosition(w.object_body, com.x(), com.y(), com.z());
  const double push_force = o.push_acceleration * mass.mass;

  // Hand: one body per link that a movable joint starts (fixed joints merge into the parent).
  const int num_links = static_cast<int>(hand.links().size());
  std::vector<int> body_link(num_links, 0);
  for (const Joint& joint : hand.joints()) {
    body_link[joint.child_link] = joint.type == JointType::kFixed ? body_link[joint.parent_link] : joint.child_link;
  }
  std::vector<dBodyID> bodies(num_links, nullptr);
  dMass link_mass;
  dMassSetSphereTotal(&link_mass, kLinkMass, kLinkInertiaRadius);
  for (int l = 0; l < num_links; ++l) {
    if (body_link[l] != l) continue;
    bodies[l] = dBodyCreate(w.world);
    dBodySetMass(bodies[l], &link_mass);
    SetBodyPose(bodies[l], T0[l]);
  }
  dBodySetKinematic(bodies[0]);  // the root: held exactly where the grasp puts it
  std::vector<Eigen::Isometry3d> T_body_link(num_links);
  for (int l = 0; l < num_links; ++l) T_body_link[l] = T0[body_link[l]].inverse() * T0[l];
  for (const HandCollision::Sphere& s : collision.spheres) {
    const dGeomID g = dCreateSphere(w.hand_space, s.radius);
    dGeomSetBody(g, bodies[body_link[s.link]]);
    const Eigen::Vector3d c = T_body_link[s.link] * s.centre;
    dGeomSetOffsetPosition(g, c.x(), c.y(), c.z());
  }
  std::vector<DofDrive> drives;
  for (int d = 0; d < hand.NumDof(); ++d) {
    const Joint& joint = hand.joints()[hand.DofJoint(d)];
    const Eigen::Isometry3d& Tc = T0[joint.child_link];
    const Eigen::Vector3d axis = Tc.linear() * joint.axis;
    const bool slider = joint.type == JointType::kPrismatic;
    const dJointID j = slider ? dJointCreateSlider(w.world, nullptr) : dJointCreateHinge(w.world, nullptr);
    dJointAttach(j, bodies[joint.child_link], bodies[body_link[joint.parent_link]]);
    const double start = q[kPoseJoints + d];
    const double lo = joint.lower - start, hi = joint.upper - start;
    if (slider) {
      dJointSetSliderAxis(j, axis.x(), axis.y(), axis.z());
      dJointSetSliderParam(j, dParamLoStop, lo);
      dJointSetSliderParam(j, dParamHiStop, hi);
    } else {
      dJointSetHingeAnchor(j, Tc.translation().x(), Tc.translation().y(), Tc.translation().z());
      dJointSetHingeAxis(j, axis.x(), axis.y(), axis.z());
      if (joint.type == JointType::kRevolute) {
        dJointSetHingeParam(j, dParamLoStop, lo);
        dJointSetHingeParam(j, dParamHiStop, hi);
      }
    }
    drives.push_back({j, slider, start, result.refined_q[kPoseJoints + d]});
  }

  auto set_param = [](const DofDrive& d, int param, double value) {
    d.slider ? dJointSetSliderParam(d.joint, param, value) : dJointSetHingeParam(d.joint, param, value);
  };
  // The PD drive k e - d v as an ODE motor (solved implicitly, so light links stay stable): it
  // steers towards the speed where the PD force vanishes, k/d e (capped at the speed limit),
  // with at most the force the PD gives now. A joint at its target pushes with no force, so
  // contact without the refinement's squeeze holds nothing, as in the protocol.
  auto drive = [&] {
    for (const DofDrive& d : drives) {
      const double e = d.target - DriveValue(d);
      const double v = d.slider ? dJointGetSliderPositionRate(d.joint) : dJointGetHingeAngleRate(d.joint);
      set_param(d, dParamVel, std::clamp(o.stiffness / o.damping * e, -o.max_speed, o.max_speed));
      set_param(d, dParamFMax, std::min(std::abs(o.stiffness * e - o.damping * v), kMaxDriveEffort));
    }
  };
  const double lin_keep = std::exp(-o.linear_damping * dt), ang_keep = std::exp(-o.angular_damping * dt);
  auto object_position = [&] {
    const dReal* p = dBodyGetPosition(w.object_body);
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  const Eigen::Vector3d start_position = object_position();
  auto healthy = [&] {
    const Eigen::Vector3d p = object_position();
    const dReal* v = dBodyGetLinearVel(w.object_body);
    const Eigen::Vector3d vel(v[0], v[1], v[2]);
    if (!p.allFinite() || !vel.allFinite() || vel.norm() > kBlowUpSpeed || (p - start_position).norm() > kBlowUpDistance) {
      return false;
    }
    for (int l = 0; l < num_links; ++l) {
      if (bodies[l] && !BodyPose(bodies[l]).matrix().allFinite()) return false;
    }
    return true;
  };
  double time = 0;
  auto snapshot = [&] {
    if (!record) return;
    ShakeFrame f;
    f.time = time;
    f.object = BodyPose(w.object_body) * Eigen::Translation3d(-com);
    f.links.resize(num_links);
    for (int l = 0; l < num_links; ++l) f.links[l] = BodyPose(bodies[body_link[l]]) * T_body_link[l];
    result.frames.push_back(std::move(f));
  };
  // One protocol step; false when the simulation blew up.
  auto step = [&](const Eigen::Vector3d& force) {
    for (int s = 0; s < o.substeps; ++s) {
      dJointGroupEmpty(w.contacts);
      w.contact_count = 0;
      dSpaceCollide2(w.object_geom, reinterpret_cast<dGeomID>(w.hand_space), &w, &NearCallback);
      drive();
      if (force.squaredNorm() > 0) dBodyAddForce(w.object_body, force.x(), force.y(), force.z());
      dWorldQuickStep(w.world, dt);
      const dReal* v = dBodyGetLinearVel(w.object_body);
      const dReal* a = dBodyGetAngularVel(w.object_body);
      dBodySetLinearVel(w.object_body, v[0] * lin_keep, v[1] * lin_keep, v[2] * lin_keep);
      dBodySetAngularVel(w.object_body, a[0] * ang_keep, a[1] * ang_keep, a[2] * ang_keep);
    }
    time += o.step;
    snapshot();
    return healthy();
  };

  snapshot();
  bool ok = true;
  for (int i = 0; i < o.settle_steps && ok; ++i) ok = step(Eigen::Vector3d::Zero());
  result.contacts_after_settle = w.contact_count;
  result.settle_displacement = (object_position() - start_position).norm();
  for (int k = 0; k < 6 && ok; ++k) {
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    dir[k / 2] = k % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d before = object_position();
    for (int i = 0; i < o.push_steps && ok; ++i) ok = step(push_force * dir);
    result.displacement[k] = ok ? (object_position() - before).norm() : std::numeric_limits<double>::infinity();
  }
  result.blew_up = !ok;
  if (result.blew_up) {
    result.failure = "simulation blew up";
  } else if (result.initial_penetration > o.max_initial_penetration) {
    // Contacts deep inside a mesh mean nothing physical (ODE sees only the triangles near each
    // sphere; a palm through two walls can "hold" a box): such grasps fail, whatever moved.
    char text[96];
    std::snprintf(text, sizeof text, "hand starts %.1f mm inside the object", 1000 * result.initial_penetration);
    result.failure = text;
  } else {
    for (int k = 0; k < 6; ++k) {
      if (result.displacement[k] >= o.success_displacement) {
        char text[96];
        std::snprintf(text, sizeof text, "object moved %.1f cm during the %s push", 100 * result.displacement[k],
                      kPushNames[k]);
        result.failure = text;
        break;
      }
    }
  }
  result.success = !result.blew_up && result.failure.empty();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace geomatch
