// The MuJoCo engine (core/sim internal; RunShakeTest in shake.cpp drives its worlds through
// MakeMujocoWorld, core/sim/sim_world.h). docs/PROTOCOL.md, "The MuJoCo engine", gives each number.
//   object  a free body at its centre of mass, of the mesh's mass and inertia at the protocol's
//           density, colliding as the convex pieces of core/sim/convex_decomposition.h;
//   hand    links merged across fixed joints into bodies of options.link_mass, the root a mocap
//           body at the grasp's base pose, every DOF a hinge or slide with the URDF's limits,
//           driven by a PD actuator (stiffness, force cap) and joint damping; coupled joints
//           as joint equality constraints (joint1 = offset + multiplier x joint2); the hand
//           collides as its links' convex hulls or as the ODE engine's spheres, never with itself;
//   gravity off in the model: the gravity protocol's pull and the paper's pushes are forces on
//           the object alone, and its damping scales its velocity after each step as ODE does.
// One compiled model per hand, object and options in each process, reset for every run.
#include <mujoco/mujoco.h>

#include <csetjmp>
#include <functional>
#include <cstring>
#include <limits>
#include <list>
#include <map>
#include <mutex>
#include <sstream>

#include "core/common/error.h"
#include "core/geometry/convex_hull.h"
#include "core/hand/kinematics.h"
#include "core/sim/convex_decomposition.h"
#include "core/sim/sim_world.h"

namespace geomatch::sim_detail {
namespace {

// MuJoCo reports fatal errors through mju_user_error; a step that hits one jumps back here and
// its world counts as blown up (MuJoCo's engine is C: no C++ frame lies between).
thread_local std::jmp_buf* g_error_jump = nullptr;
thread_local char g_last_warning[256] = "";

void OnMujocoError(const char* message) {
  if (g_error_jump) std::longjmp(*g_error_jump, 1);
  throw Error(std::string("MuJoCo: ") + message);  // outside a step: model compilation
}
void OnMujocoWarning(const char* message) { std::snprintf(g_last_warning, sizeof g_last_warning, "%s", message); }

void InstallHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = OnMujocoError;
    mju_user_warning = OnMujocoWarning;
  });
}

// Mass, centre of mass and inertia about it (mesh frame) of a closed mesh of `density`.
struct MassProperties {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};
MassProperties MeshMass(const TriMesh& mesh, double density) {
  // Signed tetrahedra from the origin: volume, first and second moments.
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of p p^T
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    const double v = a.dot(b.cross(c)) / 6;
    volume += v;
    first += v * (a + b + c) / 4;
    const Eigen::Vector3d s = a + b + c;
    second += v / 20 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties m;
  m.mass = density * volume;
  m.com = first / volume;
  const Eigen::Matrix3d about_com = density * (second - volume * m.com * m.com.transpose());
  m.inertia = Eigen::Matrix3d::Identity() * about_com.trace() - about_com;
  return m;
}

std::string Vec(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << v.x() << " " << v.y() << " " << v.z();
  return s.str();
}
std::string Quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  std::ostringstream s;
  s.precision(17);
  s << q.w() << " " << q.x() << " " << q.y() << " " << q.z();
  return s.str();
}
std::string Pose(const Eigen::Isometry3d& T) {
  return "pos=\"" + Vec(T.translation()) + "\" quat=\"" + Quat(T.linear()) + "\"";
}
std::string VertexList(const Eigen::Matrix<double, Eigen::Dynamic, 3>& v) {
  std::ostringstream s;
  s.precision(9);
  for (Eigen::Index i = 0; i < v.rows(); ++i) s << (i ? " " : "") << v(i, 0) << " " << v(i, 1) << " " << v(i, 2);
  return s.str();
}

// The hull vertices of `points` (empty when flat); at most `max_vertices` of them, the farthest
// from each other (MuJoCo's support function walks every vertex of a mesh hull).
Eigen::Matrix<double, Eigen::Dynamic, 3> HullVertices(const Eigen::Matrix<double, Eigen::Dynamic, 3>& points, int max_vertices) {
  if (points.rows() < 4) return {};
  const ConvexHull hull = ComputeConvexHull(points);
  if (!hull.ok) return {};
  std::vector<int> keep = hull.vertices;
  if (max_vertices >= 4 && static_cast<int>(keep.size()) > max_vertices) {
    std::vector<int> chosen = {keep[0]};
    std::vector<double> nearest(keep.size(), std::numeric_limits<double>::infinity());
    while (static_cast<int>(chosen.size()) < max_vertices) {
      size_t next = 0;
      for (size_t i = 0; i < keep.size(); ++i) {
        nearest[i] = std::min(nearest[i], (points.row(keep[i]) - points.row(chosen.back())).squaredNorm());
        if (nearest[i] > nearest[next]) next = i;
      }
      chosen.push_back(keep[next]);
    }
    keep = chosen;
  }
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(static_cast<Eigen::Index>(keep.size()), 3);
  for (size_t i = 0; i < keep.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points.row(keep[i]);
  return out;
}

// The hull of a link's meshes in the link frame (empty when flat or missing).
Eigen::Matrix<double, Eigen::Dynamic, 3> LinkHull(const Link& link, int max_vertices) {
  TriMesh mesh;
  for (const Visual& v : link.visuals) Append(mesh, Transformed(v.mesh, v.T_link_visual));
  return HullVertices(mesh.vertices, max_vertices);
}

// The model of one hand and object under one set of options, as MJCF; `body_link` gets the link
// that starts each link's body.
std::string ModelXml(const SimHand& sim_hand, const SimObject& object, const SimOptions& o, MassProperties* mass) {
  const HandModel& hand = *sim_hand.hand;
  const MujocoSettings& m = o.mujoco;
  *mass = MeshMass(object.mesh, o.density);
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco model=\"grasp\">\n<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "<option timestep=\"" << m.timestep << "\" integrator=\"implicit\" cone=\""
    << (m.elliptic_cones ? "elliptic" : "pyramidal") << "\" impratio=\"" << m.impratio << "\" iterations=\""
    << m.iterations << "\" noslip_iterations=\"" << m.noslip_iterations << "\" tolerance=\"" << m.tolerance
    << "\" solver=\"" << (m.solver == 0 ? "PGS" : m.solver == 1 ? "CG" : "Newton") << "\" jacobian=\""
    << (m.jacobian == 0 ? "dense" : m.jacobian == 1 ? "sparse" : "auto") << "\" gravity=\"0 0 0\">\n"
    << "<flag multiccd=\"" << (m.multi_ccd ? "enable" : "disable") << "\"/>\n</option>\n"
    << "<size njmax=\"1000\" nconmax=\"300\"/>\n"
    << "<default><geom contype=\"0\" conaffinity=\"0\" condim=\"3\" friction=\"" << o.friction << " 0.005 0.0001\" "
    << "solref=\"" << m.solref_timeconst << " " << m.solref_dampratio << "\" solimp=\"" << m.solimp_dmin << " "
    << m.solimp_dmax << " " << m.solimp_width << "\" margin=\"" << m.margin << "\"/></default>\n<asset>\n";
  const ConvexDecomposition& pieces = ObjectPieces(object);
  for (size_t k = 0; k < pieces.pieces.size(); ++k) {
    const Eigen::Matrix<double, Eigen::Dynamic, 3> v = HullVertices(pieces.pieces[k].vertices, m.max_hull_vertices);
    x << "<mesh name=\"object" << k << "\" vertex=\"" << VertexList(v.rowwise() - mass->com.transpose()) << "\"/>\n";
  }
  const int links = static_cast<int>(hand.links().size());
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 3>> hulls(links);
  if (m.hand_geometry == HandGeometry::kLinkHulls) {
    for (int l = 0; l < links; ++l) {
      hulls[l] = LinkHull(hand.links()[l], m.max_hull_vertices);
      if (hulls[l].rows() > 0) x << "<mesh name=\"link" << l << "\" vertex=\"" << VertexList(hulls[l]) << "\"/>\n";
    }
  }
  x << "</asset>\n<worldbody>\n<body name=\"object\" pos=\"" << Vec(mass->com) << "\">\n<freejoint/>\n"
    << "<inertial pos=\"0 0 0\" mass=\"" << mass->mass << "\" fullinertia=\"" << mass->inertia(0, 0) << " "
    << mass->inertia(1, 1) << " " << mass->inertia(2, 2) << " " << mass->inertia(0, 1) << " " << mass->inertia(0, 2)
    << " " << mass->inertia(1, 2) << "\"/>\n";
  for (size_t k = 0; k < pieces.pieces.size(); ++k) {
    x << "<geom type=\"mesh\" mesh=\"object" << k << "\" contype=\"1\" conaffinity=\"2\"/>\n";
  }
  x << "</body>\n";
  // The hand at joint values 0, its bodies nested as its links are; the root a mocap body.
  const auto T_ref = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(hand.NumDof())));
  std::vector<int> body_link(links, 0);
  for (const Joint& j : hand.joints()) {
    body_link[j.child_link] = j.type == JointType::kFixed ? body_link[j.parent_link] : j.child_link;
  }
  std::vector<std::vector<int>> merged(links), children(links);
  for (int l = 0; l < links; ++l) {
    merged[body_link[l]].push_back(l);
    if (l > 0 && body_link[l] == l) children[body_link[hand.joints()[hand.links()[l].parent_joint].parent_link]].push_back(l);
  }
  const double inertia = 0.4 * o.link_mass * o.link_inertia_radius * o.link_inertia_radius;
  std::function<void(int)> body = [&](int b) {
    if (b == 0) {
      x << "<body name=\"hand\" mocap=\"true\">\n";
    } else {
      const Joint& j = hand.joints()[hand.links()[b].parent_joint];
      const Eigen::Isometry3d T = T_ref[body_link[j.parent_link]].inverse() * T_ref[b];
      x << "<body name=\"b" << b << "\" " << Pose(T) << ">\n<inertial pos=\"0 0 0\" mass=\"" << o.link_mass
        << "\" diaginertia=\"" << inertia << " " << inertia << " " << inertia << "\"/>\n"
        << "<joint name=\"j" << b << "\" type=\"" << (j.type == JointType::kPrismatic ? "slide" : "hinge") << "\" axis=\""
        << Vec(j.axis) << "\" damping=\"" << std::max(o.damping, m.min_drive_damping) << "\" armature=\"" << m.armature
        << "\"";
      if (j.type != JointType::kContinuous) x << " limited=\"true\" range=\"" << j.lower << " " << j.upper << "\"";
      x << "/>\n";
    }
    for (int l : merged[b]) {
      const Eigen::Isometry3d T_body_link = T_ref[b].inverse() * T_ref[l];
      if (m.hand_geometry == HandGeometry::kLinkHulls) {
        if (hulls[l].rows() > 0) {
          x << "<geom type=\"mesh\" mesh=\"link" << l << "\" " << Pose(T_body_link) << " contype=\"2\" conaffinity=\"1\"/>\n";
        }
      }
    }
    if (m.hand_geometry == HandGeometry::kSpheres) {
      for (const HandCollision::Sphere& s : sim_hand.collision.spheres) {
        if (body_link[s.link] != b) continue;
        x << "<geom type=\"sphere\" size=\"" << s.radius << "\" pos=\"" << Vec(T_ref[b].inverse() * T_ref[s.link] * s.centre)
          << "\" contype=\"2\" conaffinity=\"1\"/>\n";
      }
    }
    for (int c : children[b]) body(c);
    x << "</body>\n";
  };
  body(0);
  x << "</worldbody>\n<equality>\n";
  for (const Joint& j : hand.joints()) {
    if (!j.Coupled()) continue;
    x << "<joint joint1=\"j" << j.child_link << "\" joint2=\"j" << hand.joints()[hand.DofJoint(j.coupling.dof)].child_link
      << "\" polycoef=\"" << j.coupling.offset << " " << j.coupling.multiplier << " 0 0 0\" solref=\""
      << m.coupling_timeconst << " 1\"/>\n";
  }
  x << "</equality>\n<actuator>\n";
  for (int d = 0; d < hand.NumDof(); ++d) {
    x << "<general joint=\"j" << hand.joints()[hand.DofJoint(d)].child_link << "\" biastype=\"affine\" gainprm=\"" << o.stiffness
      << "\" biasprm=\"0 " << -o.stiffness << " 0\" forcelimited=\"true\" forcerange=\"" << -o.max_drive_effort << " "
      << o.max_drive_effort << "\"/>\n";
  }
  x << "</actuator>\n</mujoco>\n";
  return x.str();
}

struct CompiledModel {
  mjModel* model = nullptr;
  MassProperties mass;
  int object_body = -1, object_qpos = -1, object_dof = -1;
  std::vector<int> joint_qpos;  // per hand joint (HandModel order): its qpos address, or -1
  std::vector<int> joint_dof;   // and its dof address
  struct Coupling {
    int qpos, dof, actuated_qpos, actuated_dof;
    double multiplier, offset;
  };
  std::vector<Coupling> couplings;
  std::vector<int> link_body;   // per link: the MuJoCo body that carries it
  std::vector<Eigen::Isometry3d> T_body_link;
  ~CompiledModel() { mj_deleteModel(model); }
};

std::shared_ptr<const CompiledModel> Compile(const SimHand& hand, const SimObject& object, const SimOptions& o) {
  InstallHandlers();
  auto c = std::make_shared<CompiledModel>();
  const std::string xml = ModelXml(hand, object, o, &c->mass);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "grasp.xml", static_cast<int>(xml.size())) != 0) throw Error("MuJoCo: cannot stage the model");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "grasp.xml")], xml.data(), xml.size());
  char error[1000] = "";
  c->model = mj_loadXML("grasp.xml", vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!c->model) throw Error("MuJoCo could not build the grasp's model: " + std::string(error));
  const HandModel& model = *hand.hand;
  c->object_body = mj_name2id(c->model, mjOBJ_BODY, "object");
  c->object_qpos = c->model->jnt_qposadr[c->model->body_jntadr[c->object_body]];
  c->object_dof = c->model->jnt_dofadr[c->model->body_jntadr[c->object_body]];
  const int links = static_cast<int>(model.links().size());
  std::vector<int> body_link(links, 0);
  for (const Joint& j : model.joints()) body_link[j.child_link] = j.type == JointType::kFixed ? body_link[j.parent_link] : j.child_link;
  const auto T_ref = LinkTransforms(model, MakePose(model, Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.NumDof())));
  for (int l = 0; l < links; ++l) {
    const std::string name = body_link[l] == 0 ? "hand" : "b" + std::to_string(body_link[l]);
    c->link_body.push_back(mj_name2id(c->model, mjOBJ_BODY, name.c_str()));
    c->T_body_link.push_back(T_ref[body_link[l]].inverse() * T_ref[l]);
  }
  for (const Joint& j : model.joints()) {
    const int id = j.Moves() ? mj_name2id(c->model, mjOBJ_JOINT, ("j" + std::to_string(j.child_link)).c_str()) : -1;
    c->joint_qpos.push_back(id >= 0 ? c->model->jnt_qposadr[id] : -1);
    c->joint_dof.push_back(id >= 0 ? c->model->jnt_dofadr[id] : -1);
  }
  for (size_t k = 0; k < model.joints().size(); ++k) {
    const Joint& j = model.joints()[k];
    if (!j.Coupled()) continue;
    const int a = model.DofJoint(j.coupling.dof);
    c->couplings.push_back({c->joint_qpos[k], c->joint_dof[k], c->joint_qpos[a], c->joint_dof[a], j.coupling.multiplier,
                            j.coupling.offset});
  }
  return c;
}

// Compiled models of this process, by hand, object and options (most recent first, bounded).
std::shared_ptr<const CompiledModel> ModelFor(const SimHand& hand, const SimObject& object, const SimOptions& o) {
  static std::mutex lock;
  static std::list<std::pair<std::string, std::shared_ptr<const CompiledModel>>> cache;
  // Every number of the options, the protocol's steps and forces included (a few more models
  // than strictly needed, but no number can be forgotten).
  const std::string key = hand.id + ' ' + object.id + ' ' + OptionsText(o);
  std::lock_guard<std::mutex> guard(lock);
  for (auto it = cache.begin(); it != cache.end(); ++it) {
    if (it->first == key) {
      cache.splice(cache.begin(), cache, it);
      return it->second;
    }
  }
  auto model = Compile(hand, object, o);
  cache.emplace_front(key, model);
  if (cache.size() > 32) cache.pop_back();
  return model;
}

Eigen::Isometry3d BodyPose(const mjData* d, int body) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  const mjtNum* q = d->xquat + 4 * body;
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  return T;
}

class MujocoWorld : public SimWorld {
 public:
  explicit MujocoWorld(const WorldInputs& in)
      : o_(in.options), frames_(in.frames), compiled_(ModelFor(in.hand, in.object, in.options)), m_(compiled_->model) {
    d_ = mj_makeData(m_);
    if (!d_) throw Error("MuJoCo could not allocate the grasp's data");
    const HandModel& hand = *in.hand.hand;
    const Eigen::Isometry3d& root = in.T0[0];
    for (int k = 0; k < 3; ++k) d_->mocap_pos[k] = root.translation()[k];
    const Eigen::Quaterniond r(root.linear());
    d_->mocap_quat[0] = r.w(), d_->mocap_quat[1] = r.x(), d_->mocap_quat[2] = r.y(), d_->mocap_quat[3] = r.z();
    for (size_t j = 0; j < hand.joints().size(); ++j) {
      if (compiled_->joint_qpos[j] >= 0) d_->qpos[compiled_->joint_qpos[j]] = JointValue(hand.joints()[j], in.q);
    }
    for (int dof = 0; dof < hand.NumDof(); ++dof) d_->ctrl[dof] = in.targets[kPoseJoints + dof];
    mj_forward(m_, d_);
    start_ = ObjectPosition();
    start_rotation_ = BodyPose(d_, compiled_->object_body).linear();
    steps_per_step_ = static_cast<int>(std::lround(o_.step / o_.mujoco.timestep));
    Snapshot();
  }
  ~MujocoWorld() override { mj_deleteData(d_); }
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  bool Step(const Eigen::Vector3d& force) override {
    const Eigen::Vector3d total = force + compiled_->mass.mass * gravity_;
    const double dt = o_.mujoco.timestep;
    const double lin_keep = std::exp(-o_.linear_damping * dt), ang_keep = std::exp(-o_.angular_damping * dt);
    for (int s = 0; s < steps_per_step_; ++s) {
      mjtNum* f = d_->xfrc_applied + 6 * compiled_->object_body;
      for (int k = 0; k < 3; ++k) f[k] = total[k];
      if (!StepOnce()) return false;
      mjtNum* v = d_->qvel + compiled_->object_dof;
      for (int k = 0; k < 3; ++k) v[k] *= lin_keep, v[3 + k] *= ang_keep;
      ProjectCouplings();
    }
    time_ += o_.step;
    // mj_step leaves the poses of the state before its integration: bring them up to date.
    mj_kinematics(m_, d_);
    Snapshot();
    return Healthy();
  }
  void SetGravity(const Eigen::Vector3d& g) override { gravity_ = g; }
  // From the free joint's state (the body sits at the centre of mass), which mj_step has brought
  // to the step's end.
  Eigen::Vector3d ObjectPosition() const override {
    const mjtNum* p = d_->qpos + compiled_->object_qpos;
    return Eigen::Vector3d(p[0], p[1], p[2]);
  }
  Eigen::Vector3d StartPosition() const override { return start_; }
  double ObjectTurn() const override {
    const mjtNum* q = d_->qpos + compiled_->object_qpos + 3;
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    return Eigen::AngleAxisd(start_rotation_.transpose() * R).angle();
  }
  double ObjectMass() const override { return compiled_->mass.mass; }
  int contacts() const override { return d_->ncon; }
  Eigen::Isometry3d ObjectPose() const override {
    return BodyPose(d_, compiled_->object_body) * Eigen::Translation3d(-compiled_->mass.com);
  }
  std::vector<FrameContact> ContactsNow() const override {
    std::vector<FrameContact> out;
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& c = d_->contact[i];
      mjtNum local[6];
      mj_contactForce(m_, d_, i, local);
      const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> frame(c.frame);
      // The frame's first row is the normal, from geom1 to geom2; the force acts on geom2.
      const Eigen::Vector3d normal = frame.row(0).transpose();
      const Eigen::Vector3d on_second = frame.transpose() * Eigen::Vector3d(local[0], local[1], local[2]);
      const bool object_first = m_->geom_bodyid[c.geom1] == compiled_->object_body;
      FrameContact fc;
      fc.point = Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
      fc.normal = object_first ? normal : Eigen::Vector3d(-normal);
      fc.force = object_first ? Eigen::Vector3d(-on_second) : on_second;
      const int hand_body = m_->geom_bodyid[object_first ? c.geom2 : c.geom1];
      for (size_t l = 0; l < compiled_->link_body.size() && fc.link < 0; ++l) {
        if (compiled_->link_body[l] == hand_body) fc.link = static_cast<int>(l);
      }
      out.push_back(fc);
    }
    return out;
  }

 private:
  // Each coupled joint put exactly on its coupling after a step, as the ODE engine does: the
  // equality constraint carries the linkage's forces, but it is soft (its time constant cannot
  // go below two steps) and would let the linkage stretch by a few milliradians under load.
  void ProjectCouplings() {
    for (const CompiledModel::Coupling& c : compiled_->couplings) {
      d_->qpos[c.qpos] = c.multiplier * d_->qpos[c.actuated_qpos] + c.offset;
      d_->qvel[c.dof] = c.multiplier * d_->qvel[c.actuated_dof];
    }
  }
  // One mj_step; false when MuJoCo raised an error or found a bad acceleration (and reset).
  bool StepOnce() {
    std::jmp_buf jump;
    g_error_jump = &jump;
    if (setjmp(jump) != 0) {
      g_error_jump = nullptr;
      return false;
    }
    const int bad_before = d_->warning[mjWARN_BADQACC].number;
    mj_step(m_, d_);
    g_error_jump = nullptr;
    return d_->warning[mjWARN_BADQACC].number == bad_before;
  }
  bool Healthy() const {
    const Eigen::Vector3d p = ObjectPosition();
    const Eigen::Vector3d v(d_->qvel[compiled_->object_dof], d_->qvel[compiled_->object_dof + 1],
                            d_->qvel[compiled_->object_dof + 2]);
    return p.allFinite() && v.allFinite() && v.norm() <= o_.blow_up_speed && (p - start_).norm() <= o_.blow_up_distance;
  }
  void Snapshot() {
    if (!frames_) return;
    ShakeFrame f;
    f.time = time_;
    f.links.resize(compiled_->link_body.size());
    for (size_t l = 0; l < f.links.size(); ++l) f.links[l] = BodyPose(d_, compiled_->link_body[l]) * compiled_->T_body_link[l];
    // The frame holds the mesh frame's pose: the body sits at the centre of mass.
    f.object = BodyPose(d_, compiled_->object_body) * Eigen::Translation3d(-compiled_->mass.com);
    f.contacts = ContactsNow();
    frames_->push_back(std::move(f));
  }

  const SimOptions& o_;
  std::vector<ShakeFrame>* frames_;
  std::shared_ptr<const CompiledModel> compiled_;
  const mjModel* m_;
  mjData* d_ = nullptr;
  Eigen::Vector3d gravity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d start_rotation_ = Eigen::Matrix3d::Identity();
  int steps_per_step_ = 1;
  double time_ = 0;
};

}  // namespace

std::unique_ptr<SimWorld> MakeMujocoWorld(const WorldInputs& in) { return std::make_unique<MujocoWorld>(in); }

}  // namespace geomatch::sim_detail
