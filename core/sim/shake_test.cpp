#include "core/sim/shake_test.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/sim/ode_util.h"
#include "core/sim/shake_world.h"

namespace geomatch {

const char* const kPushNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

const char* ProtocolName(Protocol protocol) { return protocol == Protocol::kGravity ? "gravity" : "gendexgrasp"; }

Protocol ParseProtocol(const std::string& name) {
  if (name == "gendexgrasp") return Protocol::kGenDexGrasp;
  if (name == "gravity") return Protocol::kGravity;
  throw Error("unknown protocol '" + name + "' (known: gendexgrasp, gravity)");
}

SimOptions ProtocolOptions(Protocol protocol) {
  SimOptions o;
  o.softness_step = o.step / o.substeps;
  if (protocol == Protocol::kGenDexGrasp) return o;
  o.protocol = Protocol::kGravity;
  o.step = 1.0 / 60;
  o.substeps = 8;  // the reference's 2 flip 12 of 48 verdicts against 16 substeps (PROTOCOL.md)
  o.friction = 3;
  o.density = 500;
  o.stiffness = 1000;
  o.damping = 0;
  o.linear_damping = 0;
  o.angular_damping = 0;
  o.gravity = 9.8;
  o.trial_steps = 100;
  o.settle_steps = 0;
  o.push_steps = 0;
  o.softness_step = o.step / o.substeps;
  return o;
}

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
  if (o.protocol == Protocol::kGravity) {
    const int trial = step / std::max(1, o.trial_steps);
    return trial >= 6 ? "done" : std::string("gravity ") + kPushNames[trial];
  }
  if (step < o.settle_steps) return "settle";
  const int push = (step - o.settle_steps) / std::max(1, o.push_steps);
  if (push >= 6) return "done";
  return std::string("push ") + kPushNames[push];
}

double ProtocolDuration(const SimOptions& o) {
  if (o.protocol == Protocol::kGravity) return 6 * o.trial_steps * o.step;
  return (o.settle_steps + 6 * o.push_steps) * o.step;
}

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

namespace {

// The deepest point of the hand cloud inside the object at link transforms T (m; 0 if none).
double DeepestPenetration(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T, const SurfaceDistance& object) {
  double deepest = 0;
  for (int i = 0; i < cloud.Size(); ++i) {
    const Eigen::Vector3d p = T[cloud.link[i]] * cloud.p_link.row(i).transpose();
    deepest = std::max(deepest, -object.Signed(p));
  }
  return deepest;
}

// The six pushes, one window each; a window that blew up moves infinitely far. False if one did.
bool Push(sim_detail::ShakeWorld& world, const SimOptions& o, std::array<double, 6>* displacement) {
  const double force = o.push_acceleration * world.ObjectMass();
  bool ok = true;
  for (int k = 0; k < 6 && ok; ++k) {
    Eigen::Vector3d dir = Eigen::Vector3d::Zero();
    dir[k / 2] = k % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d before = world.ObjectPosition();
    for (int i = 0; i < o.push_steps && ok; ++i) ok = world.Step(force * dir);
    (*displacement)[k] = ok ? (world.ObjectPosition() - before).norm() : std::numeric_limits<double>::infinity();
  }
  return ok;
}

constexpr double kGoneDistance = 0.05;  // m: an object this far away and touching nothing has fallen out

// kGravity: six worlds from the grasp, each with gravity along one axis direction; the contacts
// at each trial's end and how far the object moved. The recording plays the trials one after
// another. False if one blew up.
bool GravityTrials(const HandModel& hand, const HandCollision& collision, const SimObject& object,
                   const std::vector<Eigen::Isometry3d>& T0, const Eigen::VectorXd& q, const SimOptions& o,
                   ShakeResult* result, bool record) {
  for (int k = 0; k < 6; ++k) {
    std::vector<ShakeFrame> frames;
    sim_detail::ShakeWorld world(hand, collision, object, T0, q, result->refined_q, o, record ? &frames : nullptr);
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    g[k / 2] = (k % 2 == 0 ? 1.0 : -1.0) * o.gravity;
    world.SetGravity(g);
    bool ok = true, gone = false;
    for (int i = 0; i < o.trial_steps && ok && !gone; ++i) {
      ok = world.Step(Eigen::Vector3d::Zero());
      // Fallen out of the hand: the trial is lost (and free fall is not a blow-up).
      gone = world.contacts() == 0 && (world.ObjectPosition() - world.StartPosition()).norm() > kGoneDistance;
    }
    result->trial_contacts[k] = ok && !gone ? world.contacts() : 0;
    result->displacement[k] = ok ? (world.ObjectPosition() - world.StartPosition()).norm()
                                 : std::numeric_limits<double>::infinity();
    if (k == 0) result->contacts_after_settle = result->trial_contacts[0];
    const double offset = k * o.trial_steps * o.step;
    for (ShakeFrame& f : frames) {
      if (k > 0 && f.time == 0) continue;  // each trial's start is the grasp: shown once
      f.time += offset;
      result->frames.push_back(std::move(f));
    }
    if (!ok) return false;
  }
  return true;
}

// The verdict from what the physics did: blown up, started too deep, or moved too far.
void Judge(const SimOptions& o, ShakeResult* result) {
  if (result->blew_up) {
    result->failure = "simulation blew up";
  } else if (result->initial_penetration > o.max_initial_penetration) {
    // Contacts deep inside a mesh mean nothing physical (ODE sees only the triangles near each
    // sphere; a palm through two walls can "hold" a box): such grasps fail, whatever moved.
    char text[96];
    std::snprintf(text, sizeof text, "hand starts %.1f mm inside the object", 1000 * result->initial_penetration);
    result->failure = text;
  } else if (o.protocol == Protocol::kGravity) {
    for (int k = 0; k < 6; ++k) {
      if (result->trial_contacts[k] == 0) {
        char text[96];
        std::snprintf(text, sizeof text, "lost the object under gravity along %s (it moved %.1f cm)", kPushNames[k],
                      100 * result->displacement[k]);
        result->failure = text;
        break;
      }
    }
  } else {
    for (int k = 0; k < 6; ++k) {
      if (result->displacement[k] >= o.success_displacement) {
        char text[96];
        std::snprintf(text, sizeof text, "object moved %.1f cm during the %s push", 100 * result->displacement[k],
                      kPushNames[k]);
        result->failure = text;
        break;
      }
    }
  }
  result->success = !result->blew_up && result->failure.empty();
}

}  // namespace

SimHand PrepareSimHand(const HandModel& hand) {
  return {&hand, MakeHandCollision(hand), SampleHandCloud(hand, RestPose(hand), kHandCloudSize, kHandCloudSeed)};
}

ShakeResult RunShakeTest(const SimHand& hand, const SimObject& object, const Eigen::VectorXd& q,
                         const SimOptions& options, bool record) {
  return RunShakeTest(*hand.hand, hand.collision, hand.cloud, object, q, options, record);
}

ShakeResult RunShakeTest(const HandModel& hand, const HandCollision& collision, const HandCloud& cloud,
                         const SimObject& object, const Eigen::VectorXd& q, const SimOptions& o, bool record) {
  const auto wall_start = std::chrono::steady_clock::now();
  CheckPose(hand, q);
  const auto T0 = LinkTransforms(hand, q);
  sim_detail::EnsureOde();
  ShakeResult result;
  result.initial_penetration = DeepestPenetration(cloud, T0, *object.distance);
  result.refined_q = o.refine ? RefineGrasp(hand, cloud, *object.distance, q, o) : q;

  if (o.protocol == Protocol::kGravity) {
    result.blew_up = !GravityTrials(hand, collision, object, T0, q, o, &result, record);
  } else {
    sim_detail::ShakeWorld world(hand, collision, object, T0, q, result.refined_q, o, record ? &result.frames : nullptr);
    bool ok = true;
    for (int i = 0; i < o.settle_steps && ok; ++i) ok = world.Step(Eigen::Vector3d::Zero());
    result.contacts_after_settle = world.contacts();
    result.settle_displacement = (world.ObjectPosition() - world.StartPosition()).norm();
    result.settle_rotation = world.ObjectTurn();
    ok = ok && Push(world, o, &result.displacement);
    result.blew_up = !ok;
  }
  Judge(o, &result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace geomatch
