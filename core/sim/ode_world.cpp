#include "core/sim/ode_world.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.h"
#include "core/hand/kinematics.h"
#include "core/sim/ode_util.h"
#include "core/sim/sim_contacts.h"

namespace geomatch::sim_detail {
namespace {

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
  int contacts_per_sphere = 4;
  int contacts_per_body = 0;  // 0: all
  std::vector<FoundContact> found;  // this ODE step's contacts, before they become joints
  std::vector<dJointFeedback> feedback;  // their forces, when recording
  int contact_count = 0;
};

// Collects what ODE finds between the object (a) and one hand sphere (b): the deepest
// `contacts_per_sphere` of its (at most 4) contacts. AttachContacts makes them joints.
void NearCallback(void* data, dGeomID a, dGeomID b) {
  auto* w = static_cast<World*>(data);
  constexpr int kMax = 4;
  dContact contact[kMax];
  int n = dCollide(a, b, kMax, &contact[0].geom, sizeof(dContact));
  if (n > w->contacts_per_sphere) {
    std::partial_sort(contact, contact + w->contacts_per_sphere, contact + n,
                      [](const dContact& x, const dContact& y) { return x.geom.depth > y.geom.depth; });
    n = w->contacts_per_sphere;
  }
  for (int i = 0; i < n; ++i) w->found.push_back({contact[i], dGeomGetBody(a), dGeomGetBody(b)});
}



class OdeWorld : public SimWorld {
 public:
  explicit OdeWorld(const WorldInputs& in);
  bool Step(const Eigen::Vector3d& force) override;
  void SetGravity(const Eigen::Vector3d& g) override { dWorldSetGravity(w.world, g.x(), g.y(), g.z()); }
  Eigen::Vector3d ObjectPosition() const override {
    const dReal* p = dBodyGetPosition(w.object_body);
    return Eigen::Vector3d(p[0], p[1], p[2]);
  }
  Eigen::Vector3d StartPosition() const override { return start_position; }
  double ObjectTurn() const override {
    return Eigen::AngleAxisd(start_rotation.transpose() * BodyPose(w.object_body).linear()).angle();
  }
  double ObjectMass() const override { return mass; }
  int contacts() const override { return w.contact_count; }
  std::vector<FrameContact> ContactsNow() const override;
  Eigen::Isometry3d ObjectPose() const override { return BodyPose(w.object_body) * Eigen::Translation3d(-com); }

 private:
  bool StepOrThrow(const Eigen::Vector3d& force);
  void SetUpWorld();
  void BuildObject(const SimObject& object);
  void BuildHand(const HandCollision& collision, const std::vector<Eigen::Isometry3d>& T0);
  void BuildDrives(const std::vector<Eigen::Isometry3d>& T0, const Eigen::VectorXd& q, const Eigen::VectorXd& targets);
  void Drive();
  void ProjectCouplings();
  bool Finite() const;
  void JointState(const Joint& joint, double* value, double* rate) const;
  bool Healthy() const;
  void Snapshot();

  // Before the world exists: ODE initialised for this thread, and QuickStep's process-wide
  // generator (it reorders constraints) reseeded, so a run depends only on its inputs (run tests
  // in parallel as processes, not threads).
  struct Prelude {
    Prelude() {
      EnsureOde();
      dRandSetSeed(0);
    }
  } prelude;
  const HandModel& hand;
  const SimOptions& o;
  std::vector<ShakeFrame>* frames;
  World w;
  double dt;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // object centre of mass in its mesh frame
  double mass = 0;
  int num_links = 0;
  std::vector<int> body_link;             // the link whose body carries each link
  std::vector<dBodyID> bodies;            // per link that starts a body, else null
  std::vector<Eigen::Isometry3d> T_body_link;
  std::vector<DofDrive> drives;
  bool direct_solver = false;  // dWorldStep instead of QuickStep: for hands with coupled joints
  // Per link that starts a body: the links starting bodies in its subtree, itself first.
  std::vector<std::vector<int>> subtree_bodies;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d start_rotation = Eigen::Matrix3d::Identity();
  double time = 0;
};


void OdeWorld::SetUpWorld() {
  dWorldSetGravity(w.world, 0, 0, 0);
  const auto [erp, cfm] = SoftnessAtStep(o.erp, o.cfm, o.softness_step, dt);
  dWorldSetERP(w.world, erp);
  dWorldSetCFM(w.world, cfm);
  dWorldSetQuickStepNumIterations(w.world, o.solver_iterations);
  dWorldSetContactMaxCorrectingVel(w.world, o.max_correcting_speed);
  dWorldSetContactSurfaceLayer(w.world, o.surface_layer);
  dWorldSetAutoDisableFlag(w.world, 0);
  w.contacts_per_sphere = std::clamp(o.contacts_per_sphere, 1, 4);
  w.contacts_per_body = std::max(0, o.contacts_per_body);
  w.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
  w.surface.mu = o.friction;
  const auto [soft_erp, soft_cfm] = SoftnessAtStep(o.contact_erp, o.contact_cfm, o.softness_step, dt);
  w.surface.soft_erp = soft_erp;
  w.surface.soft_cfm = soft_cfm;
}

// The object: a trimesh body with its centre of mass at the body origin.
void OdeWorld::BuildObject(const SimObject& object) {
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
  dMass m;
  dMassSetTrimesh(&m, o.density, w.object_geom);
  com = Eigen::Vector3d(m.c[0], m.c[1], m.c[2]);
  dMassTranslate(&m, -com.x(), -com.y(), -com.z());
  if (!dMassCheck(&m)) {
    throw Error("object '" + object.name + "' has invalid mass properties (is the mesh closed and outward-facing?)");
  }
  w.object_body = dBodyCreate(w.world);
  dBodySetMass(w.object_body, &m);
  dGeomSetBody(w.object_geom, w.object_body);
  dGeomSetOffsetPosition(w.object_geom, -com.x(), -com.y(), -com.z());
  dBodySetPosition(w.object_body, com.x(), com.y(), com.z());
  mass = m.mass;
}

// The hand: one body per link that a movable joint starts (fixed joints merge into the parent),
// the root held kinematically where the grasp puts it, and the collision spheres.
void OdeWorld::BuildHand(const HandCollision& collision, const std::vector<Eigen::Isometry3d>& T0) {
  num_links = static_cast<int>(hand.links().size());
  body_link.assign(num_links, 0);
  for (const Joint& joint : hand.joints()) {
    body_link[joint.child_link] = joint.type == JointType::kFixed ? body_link[joint.parent_link] : joint.child_link;
  }
  bodies.assign(num_links, nullptr);
  dMass link_mass;
  dMassSetSphereTotal(&link_mass, o.link_mass, o.link_inertia_radius);
  for (int l = 0; l < num_links; ++l) {
    if (body_link[l] != l) continue;
    bodies[l] = dBodyCreate(w.world);
    dBodySetMass(bodies[l], &link_mass);
    dBodySetGravityMode(bodies[l], 0);  // the hand is held, not under gravity (kGravity)
    SetBodyPose(bodies[l], T0[l]);
  }
  dBodySetKinematic(bodies[0]);
  subtree_bodies.assign(num_links, {});
  for (int l = 0; l < num_links; ++l) {
    if (!bodies[l]) continue;
    for (int at = l; at >= 0; at = at > 0 ? hand.joints()[hand.links()[at].parent_joint].parent_link : -1) {
      if (bodies[at]) subtree_bodies[at].push_back(l);
    }
  }
  T_body_link.resize(num_links);
  for (int l = 0; l < num_links; ++l) T_body_link[l] = T0[body_link[l]].inverse() * T0[l];
  for (const HandCollision::Sphere& s : collision.spheres) {
    const dGeomID g = dCreateSphere(w.hand_space, s.radius);
    dGeomSetBody(g, bodies[body_link[s.link]]);
    const Eigen::Vector3d c = T_body_link[s.link] * s.centre;
    dGeomSetOffsetPosition(g, c.x(), c.y(), c.z());
  }
}

// Every movable joint a hinge or slider between its link's body and its parent's, limited. An
// actuated joint is driven to `targets`; a coupled joint follows its actuated joint (Drive()).
void OdeWorld::BuildDrives(const std::vector<Eigen::Isometry3d>& T0, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& targets) {
  std::vector<int> drive_of_dof(hand.NumDof(), -1);
  std::vector<const Joint*> order;  // actuated joints first: a coupled joint's drive refers to one
  for (const Joint& joint : hand.joints()) if (joint.Moves() && !joint.Coupled()) order.push_back(&joint);
  for (const Joint& joint : hand.joints()) if (joint.Coupled()) order.push_back(&joint);
  for (const Joint* joint_ptr : order) {
    const Joint& joint = *joint_ptr;
    const Eigen::Isometry3d& Tc = T0[joint.child_link];
    const Eigen::Vector3d axis = Tc.linear() * joint.axis;
    const bool slider = joint.type == JointType::kPrismatic;
    const dJointID j = slider ? dJointCreateSlider(w.world, nullptr) : dJointCreateHinge(w.world, nullptr);
    dJointAttach(j, bodies[joint.child_link], bodies[body_link[joint.parent_link]]);
    const double start = JointValue(joint, q);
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
    if (joint.Coupled()) {
      const int follows = drive_of_dof[joint.coupling.dof];
      drives.push_back({j, slider, start, 0, follows, joint.coupling.multiplier, joint.coupling.offset, &joint});
    } else {
      drive_of_dof[joint.dof] = static_cast<int>(drives.size());
      drives.push_back({j, slider, start, targets[kPoseJoints + joint.dof], -1, 1, 0, &joint});
    }
  }
}

// The PD drive k e - d v as an ODE motor (solved implicitly, so light links stay stable): it
// steers towards the speed where the PD force vanishes, k/d e (capped at the speed limit), with
// at most the force the PD gives now. A joint at its target pushes with no force, so contact
// without the refinement's squeeze holds nothing, as in the protocol.
//
// A coupled joint tracks its actuated joint with its motor (the actuated joint's rate times the
// multiplier, plus the remaining error closed within one ODE step, up to options.max_coupling_effort),
// and ProjectCouplings() then puts it exactly on its coupling after each ODE step. ODE has no
// constraint that couples two hinges of different bodies. The motor alone lags when contact
// jolts the actuated joint (the four-bar gripper squeezing a box): by 0.03-0.09 rad with
// QuickStep, 0.0017 rad with ODE's direct solver, which hands with coupled joints therefore use.
// The projection on top of QuickStep's lag ratchets the box out of the jaws; on top of the direct
// solver's it is a correction of a few 1e-3 rad. The coupling is one-way: a coupled link's
// contact loads its motor, not the actuator.
void OdeWorld::Drive() {
  for (const DofDrive& d : drives) {
    if (d.follows >= 0) {
      const DofDrive& p = drives[d.follows];
      const double e = d.multiplier * DriveValue(p) + d.offset - DriveValue(d);
      SetMotor(d, d.multiplier * DriveRate(p) + e / dt, o.max_coupling_effort);
      continue;
    }
    const double e = d.target - DriveValue(d);
    const double v = DriveRate(d);
    // No damping (kGravity's drives): the motor runs at the speed cap towards the target, with
    // the spring's force; the cap is what keeps ODE's motor from overshooting.
    const double speed = o.damping > 0 ? std::clamp(o.stiffness / o.damping * e, -o.max_speed, o.max_speed)
                                       : (e > 0 ? o.max_speed : e < 0 ? -o.max_speed : 0.0);
    SetMotor(d, speed, std::min(std::abs(o.stiffness * e - o.damping * v), o.max_drive_effort));
  }
}

// A joint's value and rate as its bodies' poses and velocities show them (ODE's own hinge angle
// differs by up to 0.007 rad when contact loads the hinge off its axis; the recording and the
// coupling must agree with the poses).
void OdeWorld::JointState(const Joint& joint, double* value, double* rate) const {
  const dBodyID parent = bodies[body_link[joint.parent_link]], child = bodies[joint.child_link];
  const Eigen::Isometry3d T_joint = BodyPose(parent) * T_body_link[joint.parent_link] * joint.T_parent_joint;
  const Eigen::Isometry3d motion = T_joint.inverse() * BodyPose(child);
  const Eigen::Vector3d axis = T_joint.linear() * joint.axis;
  const dReal* wp = dBodyGetAngularVel(parent);
  const dReal* wc = dBodyGetAngularVel(child);
  const Eigen::Vector3d w_parent(wp[0], wp[1], wp[2]), w_child(wc[0], wc[1], wc[2]);
  if (joint.type == JointType::kPrismatic) {
    *value = joint.axis.dot(motion.translation());
    const dReal* vp = dBodyGetLinearVel(parent);
    const dReal* vc = dBodyGetLinearVel(child);
    const Eigen::Vector3d r = BodyPose(child).translation() - BodyPose(parent).translation();
    const Eigen::Vector3d v_rel = Eigen::Vector3d(vc[0], vc[1], vc[2]) - Eigen::Vector3d(vp[0], vp[1], vp[2]) - w_parent.cross(r);
    *rate = axis.dot(v_rel);
    return;
  }
  const Eigen::Matrix3d& R = motion.linear();
  const Eigen::Vector3d vee(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  *value = std::atan2(0.5 * joint.axis.dot(vee), 0.5 * (R.trace() - 1));
  *rate = axis.dot(w_child - w_parent);
}

// Each coupled joint's child body (and every body below it) moved rigidly so that the joint sits
// at multiplier x its actuated joint's value + offset, its velocity the coupling's rate on top of
// its parent body's motion. Drives are in joint order after the actuated ones, and joint order
// has parents first, so a body is placed after the bodies above it.
void OdeWorld::ProjectCouplings() {
  for (const DofDrive& d : drives) {
    if (d.follows < 0) continue;
    const DofDrive& p = drives[d.follows];
    const Joint& joint = *d.model;
    const dBodyID parent = bodies[body_link[joint.parent_link]], child = bodies[joint.child_link];
    double actuated = 0, actuated_rate = 0, current = 0, current_rate = 0;
    JointState(*p.model, &actuated, &actuated_rate);
    JointState(joint, &current, &current_rate);
    const double error = d.multiplier * actuated + d.offset - current;
    const double rate_error = d.multiplier * actuated_rate - current_rate;
    // Along the joint's own motion only: what ODE's hinge or slider constraint holds stays as it is.
    const Eigen::Isometry3d T_joint = BodyPose(parent) * T_body_link[joint.parent_link] * joint.T_parent_joint;
    const Eigen::Vector3d axis = T_joint.linear() * joint.axis, anchor = BodyPose(child) * Eigen::Vector3d::Zero();
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    if (d.slider) {
      delta.translation() = error * axis;
    } else {
      delta = Eigen::Translation3d(anchor) * Eigen::AngleAxisd(error, axis) * Eigen::Translation3d(-anchor);
    }
    if (!delta.matrix().allFinite() || !std::isfinite(rate_error)) return;  // Finite() reports it
    for (const int l : subtree_bodies[joint.child_link]) {
      const dBodyID b = bodies[l];
      SetBodyPose(b, delta * BodyPose(b));
      // The rate correction as a rigid motion of the subtree about the joint.
      const dReal* wb = dBodyGetAngularVel(b);
      const dReal* vb = dBodyGetLinearVel(b);
      Eigen::Vector3d w(wb[0], wb[1], wb[2]), v(vb[0], vb[1], vb[2]);
      if (d.slider) {
        v += rate_error * axis;
      } else {
        w += rate_error * axis;
        v += (rate_error * axis).cross(BodyPose(b).translation() - anchor);
      }
      dBodySetAngularVel(b, w.x(), w.y(), w.z());
      dBodySetLinearVel(b, v.x(), v.y(), v.z());
    }
  }
}

// Non-finite state never recovers, and ODE aborts the process (dxNormalize4) if it steps it
// again: checked after every ODE step. The other blow-up signs wait for the protocol step.
bool OdeWorld::Finite() const {
  if (!ObjectPosition().allFinite()) return false;
  const dReal* q = dBodyGetQuaternion(w.object_body);
  if (!Eigen::Vector4d(q[0], q[1], q[2], q[3]).allFinite()) return false;
  for (int l = 0; l < num_links; ++l) {
    if (bodies[l] && !BodyPose(bodies[l]).matrix().allFinite()) return false;
  }
  return true;
}

bool OdeWorld::Healthy() const {
  const Eigen::Vector3d p = ObjectPosition();
  const dReal* v = dBodyGetLinearVel(w.object_body);
  const Eigen::Vector3d vel(v[0], v[1], v[2]);
  if (!p.allFinite() || !vel.allFinite() || vel.norm() > o.blow_up_speed || (p - start_position).norm() > o.blow_up_distance) {
    return false;
  }
  for (int l = 0; l < num_links; ++l) {
    if (bodies[l] && !BodyPose(bodies[l]).matrix().allFinite()) return false;
  }
  return true;
}

void OdeWorld::Snapshot() {
  if (!frames) return;
  ShakeFrame f;
  f.time = time;
  f.object = BodyPose(w.object_body) * Eigen::Translation3d(-com);
  f.links.resize(num_links);
  for (int l = 0; l < num_links; ++l) f.links[l] = BodyPose(bodies[body_link[l]]) * T_body_link[l];
  f.contacts = ContactsNow();
  frames->push_back(std::move(f));
}

std::vector<FrameContact> OdeWorld::ContactsNow() const {
  std::vector<FrameContact> out;
  for (size_t i = 0; i < w.found.size(); ++i) {
    const dContactGeom& g = w.found[i].contact.geom;
    FrameContact c;
    c.point = Eigen::Vector3d(g.pos[0], g.pos[1], g.pos[2]);
    c.normal = -Eigen::Vector3d(g.normal[0], g.normal[1], g.normal[2]);  // ODE's points into the object
    if (i < w.feedback.size()) {
      const dReal* force = w.feedback[i].f1;  // on body 1, the object
      c.force = Eigen::Vector3d(force[0], force[1], force[2]);
    }
    for (int l = 0; l < num_links && c.link < 0; ++l) c.link = bodies[l] == w.found[i].hand ? l : -1;
    out.push_back(c);
  }
  return out;
}

OdeWorld::OdeWorld(const WorldInputs& in)
    : hand(*in.hand.hand), o(in.options), frames(in.frames), dt(in.options.step / in.options.substeps) {
  SetUpWorld();
  BuildObject(in.object);
  BuildHand(in.hand.collision, in.T0);
  BuildDrives(in.T0, in.q, in.targets);
  direct_solver = hand.NumCoupled() > 0;
  start_position = ObjectPosition();
  start_rotation = BodyPose(w.object_body).linear();
  Snapshot();
}

bool OdeWorld::Step(const Eigen::Vector3d& force) {
  try {
    return StepOrThrow(force);
  } catch (const OdeFault&) {
    return false;
  }
}

bool OdeWorld::StepOrThrow(const Eigen::Vector3d& force) {
  const double lin_keep = std::exp(-o.linear_damping * dt), ang_keep = std::exp(-o.angular_damping * dt);
  for (int s = 0; s < o.substeps; ++s) {
    dJointGroupEmpty(w.contacts);
    w.found.clear();
    dSpaceCollide2(w.object_geom, reinterpret_cast<dGeomID>(w.hand_space), &w, &NearCallback);
    CapContacts(w.found, w.contacts_per_body);
    // Forces are read back only when recording; feedback does not change the step.
    if (frames) w.feedback.assign(w.found.size(), dJointFeedback{});
    for (size_t i = 0; i < w.found.size(); ++i) {
      FoundContact& f = w.found[i];
      f.contact.surface = w.surface;
      const dJointID j = dJointCreateContact(w.world, w.contacts, &f.contact);
      dJointAttach(j, f.object, f.hand);
      if (frames) dJointSetFeedback(j, &w.feedback[i]);
    }
    w.contact_count = static_cast<int>(w.found.size());
    Drive();
    if (force.squaredNorm() > 0) dBodyAddForce(w.object_body, force.x(), force.y(), force.z());
    if (direct_solver) {
      dWorldStep(w.world, dt);
      if (!Finite()) return false;
      ProjectCouplings();
    } else {
      dWorldQuickStep(w.world, dt);
    }
    if (!Finite()) return false;
    const dReal* v = dBodyGetLinearVel(w.object_body);
    const dReal* a = dBodyGetAngularVel(w.object_body);
    dBodySetLinearVel(w.object_body, v[0] * lin_keep, v[1] * lin_keep, v[2] * lin_keep);
    dBodySetAngularVel(w.object_body, a[0] * ang_keep, a[1] * ang_keep, a[2] * ang_keep);
  }
  time += o.step;
  Snapshot();
  return Healthy();
}

}  // namespace

std::unique_ptr<SimWorld> MakeOdeWorld(const WorldInputs& in) { return std::make_unique<OdeWorld>(in); }

}  // namespace geomatch::sim_detail
