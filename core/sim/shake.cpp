#include "core/sim/shake.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/common/error.h"
#include "core/geometry/surface_sampler.h"
#include "core/hand/kinematics.h"
#include "core/sim/sim_world.h"

namespace geomatch {

const char* const kPushNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

const char* FailureCauseName(FailureCause cause) {
  switch (cause) {
    case FailureCause::kNone: return "";
    case FailureCause::kPenetration: return "penetration";
    case FailureCause::kPushLost: return "push";
    case FailureCause::kTrialLost: return "trial";
    case FailureCause::kBlewUp: return "blow-up";
    case FailureCause::kError: return "error";
  }
  return "";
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

namespace {

// The hand cloud in the world at link transforms T, and each point's signed distance to the
// object: what the gate and the refinement both read (computed once per test).
struct CloudDistances {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> signed_distance;
};
CloudDistances MeasureCloud(const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T, const SurfaceDistance& object) {
  CloudDistances c;
  c.points.resize(cloud.Size());
  c.signed_distance.resize(cloud.Size());
  for (int i = 0; i < cloud.Size(); ++i) {
    c.points[i] = T[cloud.link[i]] * cloud.p_link.row(i).transpose();
    c.signed_distance[i] = object.Signed(c.points[i]);
  }
  return c;
}

Eigen::VectorXd Refine(const HandModel& hand, const HandCloud& cloud, const std::vector<Eigen::Isometry3d>& T,
                       const CloudDistances& d, const Eigen::VectorXd& q, const SimOptions& options) {
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(hand.NumDof());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, hand.NumDof());
  for (int i = 0; i < cloud.Size(); ++i) {
    if (std::abs(d.signed_distance[i]) >= options.refine_distance) continue;
    const Eigen::Vector3d n = T[cloud.link[i]].linear() * cloud.n_link.row(i).transpose();
    JointJacobian(hand, T, cloud.link[i], d.points[i], J);
    gradient += J.transpose() * n;  // d/dq of sum n . p: moving p along n lowers the objective
  }
  // Adam's first step is lr * g / (|g| + eps) per coordinate: a full lr step wherever g != 0.
  // The wrist stays where IK put it, as in the reference test (it optimises the finger joints
  // only): a 0.5 rad wrist turn would swing the whole hand through the object.
  Eigen::VectorXd refined = q;
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  const std::vector<bool> wrist = hand.WristDofs();
  for (int dof = 0; dof < hand.NumDof(); ++dof) {
    const double g = gradient[dof];
    if (wrist[dof] || std::abs(g) < 1e-9) continue;
    refined[kPoseJoints + dof] =
        std::clamp(q[kPoseJoints + dof] + options.refine_step * g / (std::abs(g) + 1e-8), lo[dof], hi[dof]);
  }
  return refined;
}

}  // namespace

Eigen::VectorXd RefineGrasp(const HandModel& hand, const HandCloud& cloud, const SurfaceDistance& object,
                            const Eigen::VectorXd& q, const SimOptions& options) {
  const auto T = LinkTransforms(hand, q);
  return Refine(hand, cloud, T, MeasureCloud(cloud, T, object), q, options);
}

std::pair<size_t, size_t> PhaseFrames(const ShakeResult& result, const SimOptions& o, int k) {
  // Frame i is at time i * step (gravity trials after the first share no start frame).
  const int per = o.protocol == Protocol::kGravity ? o.trial_steps : o.push_steps;
  const bool gravity = o.protocol == Protocol::kGravity;
  const int first = (gravity ? 0 : o.settle_steps) + k * per;
  const size_t n = result.frames.size();
  // A later trial restarts from the grasp: its first frame is the one after the last trial's end.
  return {std::min<size_t>(n, first + (gravity && k > 0)), std::min<size_t>(n, first + per + 1)};
}

std::vector<PenetratingPoint> PenetratingPoints(const SimHand& hand, const SurfaceDistance& object,
                                                const Eigen::VectorXd& q) {
  CheckPose(*hand.hand, q);
  const auto T = LinkTransforms(*hand.hand, q);
  std::vector<PenetratingPoint> inside;
  for (int i = 0; i < hand.cloud.Size(); ++i) {
    const Eigen::Vector3d p = T[hand.cloud.link[i]] * hand.cloud.p_link.row(i).transpose();
    const double depth = -object.Signed(p);
    if (depth > 0) inside.push_back({p, depth});
  }
  return inside;
}

namespace {

// The deepest point of the hand cloud inside the object (m; 0 if none), and where it is.
double DeepestPenetration(const CloudDistances& d, Eigen::Vector3d* where) {
  double deepest = 0;
  for (size_t i = 0; i < d.points.size(); ++i) {
    if (-d.signed_distance[i] > deepest) {
      deepest = -d.signed_distance[i];
      *where = d.points[i];
    }
  }
  return deepest;
}

std::unique_ptr<sim_detail::SimWorld> MakeWorld(const sim_detail::WorldInputs& in) {
  return in.options.engine == Engine::kMujoco ? sim_detail::MakeMujocoWorld(in) : sim_detail::MakeOdeWorld(in);
}

// The six pushes, one window each; a window that blew up moves infinitely far. False if one did.
bool Push(sim_detail::SimWorld& world, const SimOptions& o, std::array<double, 6>* displacement) {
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

// kGravity: six worlds from the grasp, each with gravity along one axis direction; the contacts
// at each trial's end and how far the object moved. The recording plays the trials one after
// another. False if one blew up.
bool GravityTrials(const sim_detail::WorldInputs& base, ShakeResult* result, bool record) {
  const SimOptions& o = base.options;
  for (int k = 0; k < 6; ++k) {
    std::vector<ShakeFrame> frames;
    sim_detail::WorldInputs in = base;
    in.frames = record ? &frames : nullptr;
    const auto world = MakeWorld(in);
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    g[k / 2] = (k % 2 == 0 ? 1.0 : -1.0) * o.gravity;
    world->SetGravity(g);
    bool ok = true, gone = false;
    for (int i = 0; i < o.trial_steps && ok && !gone; ++i) {
      ok = world->Step(Eigen::Vector3d::Zero());
      // Fallen out of the hand: the trial is lost (and free fall is not a blow-up).
      gone = world->contacts() == 0 && (world->ObjectPosition() - world->StartPosition()).norm() > o.gone_distance;
    }
    result->trial_contacts[k] = ok && !gone ? world->contacts() : 0;
    result->displacement[k] = ok ? (world->ObjectPosition() - world->StartPosition()).norm()
                                 : std::numeric_limits<double>::infinity();
    if (k == 0) {
      result->contacts_after_settle = result->trial_contacts[0];
      if (ok && !gone) result->settled_contacts = world->ContactsNow();
      result->settled_object = world->ObjectPose();
    }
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
  char text[128];
  if (result->blew_up) {
    result->failure = "simulation blew up";
    result->cause = FailureCause::kBlewUp;
  } else if (result->initial_penetration > o.max_initial_penetration) {
    // Contacts deep inside a mesh mean nothing physical (ODE sees only the triangles near each
    // sphere; a palm through two walls can "hold" a box): such grasps fail, whatever moved.
    std::snprintf(text, sizeof text, "hand starts %.1f mm inside the object", 1000 * result->initial_penetration);
    result->failure = text;
    result->cause = FailureCause::kPenetration;
  } else if (o.protocol == Protocol::kGravity) {
    for (int k = 0; k < 6; ++k) {
      if (result->trial_contacts[k] == 0) {
        std::snprintf(text, sizeof text, "lost the object under gravity along %s (it moved %.1f cm)", kPushNames[k],
                      100 * result->displacement[k]);
        result->failure = text;
        result->cause = FailureCause::kTrialLost;
        result->lost_at = k;
        break;
      }
    }
  } else {
    for (int k = 0; k < 6; ++k) {
      if (result->displacement[k] >= o.success_displacement) {
        std::snprintf(text, sizeof text, "object moved %.1f cm during the %s push", 100 * result->displacement[k],
                      kPushNames[k]);
        result->failure = text;
        result->cause = FailureCause::kPushLost;
        result->lost_at = k;
        break;
      }
    }
  }
  result->success = !result->blew_up && result->failure.empty();
}

}  // namespace

ShakeResult RunShakeTest(const SimHand& hand, const SimObject& object, const Eigen::VectorXd& q, const SimOptions& o,
                         bool record) {
  const auto wall_start = std::chrono::steady_clock::now();
  const HandModel& model = *hand.hand;
  CheckPose(model, q);
  CheckOptions(o);
  const auto T0 = LinkTransforms(model, q);
  ShakeResult result;
  result.engine = EngineName(o.engine);
  result.engine_revision = EngineRevision(o.engine);
  // One distance query per cloud point serves the gate and the refinement.
  const CloudDistances distances = MeasureCloud(hand.cloud, T0, *object.distance);
  result.initial_penetration = DeepestPenetration(distances, &result.deepest_point);
  result.refined_q = o.refine ? Refine(model, hand.cloud, T0, distances, q, o) : q;
  const sim_detail::WorldInputs in{hand, object, T0, q, result.refined_q, o, record ? &result.frames : nullptr};
  if (o.protocol == Protocol::kGravity) {
    result.blew_up = !GravityTrials(in, &result, record);
  } else {
    const auto world = MakeWorld(in);
    bool ok = true;
    for (int i = 0; i < o.settle_steps && ok; ++i) ok = world->Step(Eigen::Vector3d::Zero());
    result.contacts_after_settle = world->contacts();
    if (ok) result.settled_contacts = world->ContactsNow();
    result.settled_object = world->ObjectPose();
    result.settle_displacement = (world->ObjectPosition() - world->StartPosition()).norm();
    result.settle_rotation = world->ObjectTurn();
    ok = ok && Push(*world, o, &result.displacement);
    result.blew_up = !ok;
  }
  Judge(o, &result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace geomatch
