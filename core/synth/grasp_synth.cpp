#include "core/synth/grasp_synth.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/common/error.h"
#include "core/common/rng.h"
#include "core/hand/kinematics.h"
#include "core/ik/lm_options.h"
#include "core/ik/pose_variables.h"

namespace geomatch {
namespace {

using pose_variables::PoseAtParameters;
using pose_variables::PoseMaps;

constexpr double kTranslationBound = 1.0;  // m: the hand stays within a metre of the object frame
constexpr double kNearPair = 0.02;         // m: sphere pairs farther apart than this sit out a solve

Eigen::Matrix3d Cross(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

// Inward unit normal at x (minus the normalised distance gradient) and its derivative d n / d x,
// the latter by central differences of the grid gradient one cell apart.
void InwardNormal(const SdfGrid& sdf, const Eigen::Vector3d& x, Eigen::Vector3d* n, Eigen::Matrix3d* dn_dx) {
  Eigen::Vector3d g;
  sdf.Signed(x, &g);
  const double norm = std::max(g.norm(), 1e-9);
  const Eigen::Vector3d unit = g / norm;
  *n = -unit;
  const double h = sdf.cell();
  Eigen::Matrix3d H;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d gp, gm;
    sdf.Signed(x + h * Eigen::Vector3d::Unit(k), &gp);
    sdf.Signed(x - h * Eigen::Vector3d::Unit(k), &gm);
    H.col(k) = (gp - gm) / (2 * h);
  }
  *dn_dx = -(Eigen::Matrix3d::Identity() - unit * unit.transpose()) * H / norm;
}

struct SpherePair {
  int a, b;  // indices into the self-collision spheres
};

// The energy of grasp_synth.h for one contact assignment and fixed sets of hand points and
// sphere pairs (chosen per round), over the pose blocks (v, quat, u).
class SynthCost : public ceres::CostFunction {
 public:
  SynthCost(const SynthHand& hand, const SynthObject& object, const SynthOptions& o, const PoseMaps& maps,
            std::vector<const SynthHand::Candidate*> contacts, std::vector<int> points, std::vector<SpherePair> pairs)
      : hand_(hand), object_(object), o_(o), maps_(maps), contacts_(std::move(contacts)), points_(std::move(points)),
        pairs_(std::move(pairs)) {
    set_num_residuals(static_cast<int>(contacts_.size()) + 6 + static_cast<int>(points_.size() + pairs_.size()));
    *mutable_parameter_block_sizes() = {3, 4, hand.hand().NumDof()};
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    PoseAtParameters pose(hand_.hand(), maps_, params);
    const auto& T = pose.T();
    const SdfGrid& sdf = *object_.sdf;
    const int k = static_cast<int>(contacts_.size());
    // Contacts on the surface; their inward normals' wrench sum (force rows k..k+2, torque k+3..k+5).
    const int force_row = k, torque_row = k + 3;
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> c(k), n(k);
    std::vector<Eigen::Matrix3d> dn(k);
    for (int i = 0; i < k; ++i) {
      c[i] = T[contacts_[i]->link] * contacts_[i]->p_link;
      Eigen::Vector3d g;
      const double r = o_.w_distance * sdf.Signed(c[i], &g);
      pose.EmitRows(i, 1, &r, Eigen::MatrixXd(o_.w_distance * g.transpose()), contacts_[i]->link, c[i], residuals,
                    jacobians);
      InwardNormal(sdf, c[i], &n[i], &dn[i]);
      force += n[i];
      torque += (c[i] - object_.centre).cross(n[i]);
    }
    const double wf = o_.w_force_closure, wt = o_.w_force_closure / o_.torque_scale;
    const Eigen::Vector3d rf = wf * force, rt = wt * torque;
    pose.SetRows(force_row, 3, rf.data(), residuals, jacobians);
    pose.SetRows(torque_row, 3, rt.data(), residuals, jacobians);
    for (int i = 0; i < k && jacobians; ++i) {
      pose.AddRows(force_row, 3, Eigen::MatrixXd(wf * dn[i]), contacts_[i]->link, c[i], jacobians);
      const Eigen::Matrix3d dt = -Cross(n[i]) + Cross(c[i] - object_.centre) * dn[i];
      pose.AddRows(torque_row, 3, Eigen::MatrixXd(wt * dt), contacts_[i]->link, c[i], jacobians);
    }
    // Hand surface points out of the object.
    const HandCloud& cloud = hand_.cloud();
    int row = k + 6;
    const double zero = 0;
    for (int j : points_) {
      const Eigen::Vector3d p = T[cloud.link[j]] * cloud.p_link.row(j).transpose();
      Eigen::Vector3d g;
      const double d = sdf.Signed(p, &g);
      if (d >= 0) {
        pose.SetRows(row++, 1, &zero, residuals, jacobians);
        continue;
      }
      const double r = -o_.w_penetration * d;
      pose.EmitRows(row++, 1, &r, Eigen::MatrixXd(-o_.w_penetration * g.transpose()), cloud.link[j], p, residuals,
                    jacobians);
    }
    // Links of the hand out of each other.
    const auto& spheres = hand_.self_spheres().spheres;
    for (const SpherePair& pair : pairs_) {
      const auto& sa = spheres[pair.a];
      const auto& sb = spheres[pair.b];
      const Eigen::Vector3d xa = T[sa.link] * sa.centre, xb = T[sb.link] * sb.centre;
      const Eigen::Vector3d delta = xa - xb;
      const double dist = std::max(delta.norm(), 1e-9);
      const double overlap = sa.radius + sb.radius - dist;
      if (overlap <= 0) {
        pose.SetRows(row++, 1, &zero, residuals, jacobians);
        continue;
      }
      const double r = o_.w_self * overlap;
      pose.SetRows(row, 1, &r, residuals, jacobians);
      const Eigen::MatrixXd dr = -o_.w_self * delta.transpose() / dist;
      pose.AddRows(row, 1, dr, sa.link, xa, jacobians);
      pose.AddRows(row, 1, Eigen::MatrixXd(-dr), sb.link, xb, jacobians);
      ++row;
    }
    return true;
  }

 private:
  const SynthHand& hand_;
  const SynthObject& object_;
  const SynthOptions& o_;
  const PoseMaps& maps_;
  std::vector<const SynthHand::Candidate*> contacts_;
  std::vector<int> points_;
  std::vector<SpherePair> pairs_;
};


uint64_t Fnv(const std::string& text, uint64_t h) {
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  return h;
}

}  // namespace

uint64_t AttemptSeed(uint64_t seed, const std::string& hand, const std::string& object, int attempt) {
  uint64_t h = Fnv(hand, 1469598103934665603ull ^ seed);
  h = Fnv("/" + object + "/" + std::to_string(attempt), h);
  return h;
}

namespace {

// One annealing state: the pose blocks and the contact point chosen on each finger.
struct State {
  Eigen::Vector3d v;
  double quat[4];
  Eigen::VectorXd u;
  std::vector<int> contact;  // candidate index per finger, -1 for a finger without a contact
  double energy = std::numeric_limits<double>::infinity();
};

class Annealer {
 public:
  Annealer(const SynthHand& hand, const SynthObject& object, const SynthOptions& o)
      : hand_(hand), object_(object), o_(o), maps_(hand.hand(), kTranslationBound),
        solver_options_(PoseSolverOptions(ceres::DENSE_NORMAL_CHOLESKY, o.iterations, 1e-2, 1e-10)) {
    all_points_.resize(hand.cloud().Size());
    for (int j = 0; j < hand.cloud().Size(); ++j) all_points_[j] = j;
  }
  const PoseMaps& maps() const { return maps_; }

  // Solves the state to a local minimum of the energy (in place); returns the solver's
  // iterations. The sphere pairs a solve watches are those near each other at its start; when
  // the hand moved far enough for others to meet, the solve runs again with the new set.
  int Solve(State* s) {
    int iterations = 0;
    for (int pass = 0; pass < 3; ++pass) {
      double initial = 0;
      iterations += SolveOnce(s, &initial);
      if (pass > 0 && initial <= 1.01 * previous_ + 1e-12) break;
      previous_ = s->energy;
    }
    return iterations;
  }

 private:
  int SolveOnce(State* s, double* initial_cost) {
    const Eigen::VectorXd q = maps_.FromParameters(hand_.hand(), s->v, s->quat, s->u);
    const auto T = LinkTransforms(hand_.hand(), q);
    std::vector<SpherePair> pairs;
    const auto& spheres = hand_.self_spheres().spheres;
    for (const auto& [a, b] : hand_.sphere_pairs()) {
      const double gap = (T[spheres[a].link] * spheres[a].centre - T[spheres[b].link] * spheres[b].centre).norm() -
                         spheres[a].radius - spheres[b].radius;
      if (gap < kNearPair) pairs.push_back({a, b});
    }
    std::vector<const SynthHand::Candidate*> contacts;
    for (size_t f = 0; f < s->contact.size(); ++f) {
      if (s->contact[f] >= 0) contacts.push_back(&hand_.fingers()[f][s->contact[f]]);
    }
    SynthCost cost(hand_, object_, o_, maps_, contacts, all_points_, std::move(pairs));
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(&cost, nullptr, s->v.data(), s->quat, s->u.data());
    problem.SetManifold(s->quat, &quaternion_manifold_);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options_, &problem, &summary);
    s->energy = summary.final_cost;
    *initial_cost = summary.initial_cost;
    return static_cast<int>(summary.iterations.size());
  }

  double previous_ = 0;
  std::vector<int> all_points_;

  const SynthHand& hand_;
  const SynthObject& object_;
  const SynthOptions& o_;
  PoseMaps maps_;
  ceres::Solver::Options solver_options_;
  ceres::EigenQuaternionManifold quaternion_manifold_;
};

Eigen::Vector3d RandomDirection(Rng& rng) {
  Eigen::Vector3d d(rng.Normal(), rng.Normal(), rng.Normal());
  return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
}

// The pose's joints jolted by `sigma` (rad; sliders a tenth of it in metres), within limits.
Eigen::VectorXd JoltJoints(const HandModel& hand, Eigen::VectorXd joints, double sigma, Rng& rng) {
  const Eigen::VectorXd lo = hand.LowerLimits(), hi = hand.UpperLimits();
  for (int d = 0; d < hand.NumDof(); ++d) {
    const bool slider = hand.joints()[hand.DofJoint(d)].type == JointType::kPrismatic;
    joints[d] = std::clamp(joints[d] + (slider ? 0.1 : 1.0) * sigma * rng.Normal(), lo[d], hi[d]);
  }
  return joints;
}

// The gates before the shake test: sets the candidate's rejection and cause, empty when it passes.
// The links first: an overlap no pose can undo (links that touch by design) pushes the contacts
// off the surface too, and must not hide behind them. Which gate names it does not change what
// is kept: a grasp must pass all three.
void GateGrasp(const HandModel& model, const SynthOptions& o, SynthCandidate* result) {
  char why[192] = "";
  const SynthEnergy& e = result->energy;
  if (e.self_penetration > o.max_self_penetration) {
    const std::string& a = model.links()[e.self_pair.first].name;
    const std::string& b = model.links()[e.self_pair.second].name;
    result->cause = "links overlap: " + a + " / " + b;
    std::snprintf(why, sizeof why, "links overlap %.1f mm (%s / %s)", 1000 * e.self_penetration,
                  a.c_str(), b.c_str());
  } else if (e.distance > o.max_contact_distance) {
    std::snprintf(why, sizeof why, "contact %.1f mm off the surface", 1000 * e.distance);
    result->cause = "contact off the surface";
  } else if (e.penetration > o.max_penetration) {
    std::snprintf(why, sizeof why, "hand %.1f mm inside the object", 1000 * e.penetration);
    result->cause = "hand inside the object";
  }
  result->rejection = why;
}

}  // namespace

SynthEnergy MeasureGrasp(const SynthHand& hand, const SynthObject& object, const Eigen::VectorXd& q,
                         const std::vector<Eigen::Vector3d>& contacts, const SynthOptions& options) {
  SynthEnergy e;
  const SurfaceDistance& exact = *object.sim.distance;
  const auto T = LinkTransforms(hand.hand(), q);
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : contacts) {
    e.distance = std::max(e.distance, std::abs(exact.Signed(c)));
    Eigen::Vector3d n;
    exact.Closest(c, nullptr, &n);
    force -= n;
    torque -= (c - object.centre).cross(n) / options.torque_scale;
  }
  e.force_closure = std::sqrt(force.squaredNorm() + torque.squaredNorm());
  const HandCloud& cloud = hand.cloud();
  for (int j = 0; j < cloud.Size(); ++j) {
    e.penetration = std::max(e.penetration, -exact.Signed(T[cloud.link[j]] * cloud.p_link.row(j).transpose()));
  }
  const auto& spheres = hand.self_spheres().spheres;
  for (const auto& [a, b] : hand.sphere_pairs()) {
    const double overlap = spheres[a].radius + spheres[b].radius -
                           (T[spheres[a].link] * spheres[a].centre - T[spheres[b].link] * spheres[b].centre).norm();
    if (overlap > e.self_penetration) {
      e.self_penetration = overlap;
      e.self_pair = std::minmax(spheres[a].link, spheres[b].link);
    }
  }
  return e;
}

Eigen::VectorXd RefineGrasp(const SynthHand& hand, const SynthObject& object, const Eigen::VectorXd& q0,
                            double reach, const SynthOptions& o) {
  const HandModel& model = hand.hand();
  CheckPose(model, q0);
  Annealer annealer(hand, object, o);
  State state;
  annealer.maps().ToParameters(model, q0, &state.v, state.quat, &state.u);
  const auto T0 = LinkTransforms(model, q0);
  std::vector<std::pair<double, int>> groups;  // (distance of the nearest candidate, group)
  for (const auto& finger : hand.fingers()) {
    double nearest = std::numeric_limits<double>::infinity();
    int which = 0;
    for (int c = 0; c < static_cast<int>(finger.size()); ++c) {
      const double d = std::abs(object.sdf->Signed(T0[finger[c].link] * finger[c].p_link));
      if (d < nearest) nearest = d, which = c;
    }
    state.contact.push_back(which);
    groups.push_back({nearest, static_cast<int>(groups.size())});
  }
  std::sort(groups.begin(), groups.end());
  for (size_t k = 0; k < groups.size(); ++k) {
    if (k >= 2 && groups[k].first > reach) state.contact[groups[k].second] = -1;
  }
  annealer.Solve(&state);
  return annealer.maps().FromParameters(model, state.v, state.quat, state.u);
}

std::vector<Eigen::VectorXd> RefineGrasps(const HandModel& hand, const KeypointSet& keypoints,
                                          const std::string& object_name, const TriMesh& mesh,
                                          const std::vector<Eigen::VectorXd>& poses, std::vector<double>* seconds) {
  const SynthHand synth_hand(hand, keypoints);
  const SynthObject synth_object = MakeSynthObject(object_name, mesh);
  std::vector<Eigen::VectorXd> out;
  if (seconds) seconds->clear();
  for (const Eigen::VectorXd& q : poses) {
    const auto t0 = std::chrono::steady_clock::now();
    out.push_back(RefineGrasp(synth_hand, synth_object, q));
    if (seconds) seconds->push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return out;
}

SynthCandidate SynthesizeGrasp(const SynthHand& hand, const SynthObject& object, uint64_t seed,
                               const SynthOptions& o, const SimOptions& sim) {
  const auto wall_start = std::chrono::steady_clock::now();
  const HandModel& model = hand.hand();
  Rng rng(seed);
  Annealer annealer(hand, object, o);

  // Start: the palm faces the surface from a random side, backed off a random stand-off.
  const Eigen::Vector3d side = RandomDirection(rng);
  const double roll = 2 * M_PI * rng.Uniform();
  const Eigen::Vector3d viewpoint = object.centre + 1.0 * side;
  Eigen::VectorXd q0 = hand.solver().FacingPose(*object.sim.distance, object.centre, viewpoint, roll);
  Eigen::Vector3d entry;
  object.sim.distance->Closest(viewpoint, &entry, nullptr);
  const Eigen::Vector3d out = (entry - object.centre).norm() > 1e-6 ? Eigen::Vector3d((entry - object.centre).normalized()) : side;
  const double stand_off = o.stand_off_min + (o.stand_off_max - o.stand_off_min) * rng.Uniform();
  q0.segment<3>(kPoseTranslation) += stand_off * out;
  q0.tail(model.NumDof()) = JoltJoints(model, q0.tail(model.NumDof()), o.joint_noise, rng);

  State state;
  annealer.maps().ToParameters(model, q0, &state.v, state.quat, &state.u);
  // Contacts on a random subset of two or more of the contact groups (fingers and palm), so
  // pinches, wraps and power grasps all get tried, each a random one of the group's five
  // candidates nearest the object. (All groups at once: robotiq_3finger kept 1-3% of its
  // attempts on a lemon or a small cylinder; subsets: 13-17%.)
  const int num_fingers = static_cast<int>(hand.fingers().size());
  const int active = 2 + rng.UniformInt(num_fingers - 1);
  std::vector<int> order(num_fingers);
  for (int f = 0; f < num_fingers; ++f) order[f] = f;
  for (int f = num_fingers - 1; f > 0; --f) std::swap(order[f], order[rng.UniformInt(f + 1)]);
  const auto T0 = LinkTransforms(model, q0);
  for (const auto& finger : hand.fingers()) {
    std::vector<std::pair<double, int>> by_distance;
    for (int c = 0; c < static_cast<int>(finger.size()); ++c) {
      by_distance.push_back({object.sdf->Signed(T0[finger[c].link] * finger[c].p_link), c});
    }
    const int keep = std::min<int>(5, by_distance.size());
    std::partial_sort(by_distance.begin(), by_distance.begin() + keep, by_distance.end());
    state.contact.push_back(by_distance[rng.UniformInt(keep)].second);
  }
  for (int k = active; k < num_fingers; ++k) state.contact[order[k]] = -1;

  SynthCandidate result;
  result.solver_iterations += annealer.Solve(&state);
  State best = state;
  double temperature = o.temperature;
  for (int round = 1; round < o.rounds; ++round) {
    State proposal = state;
    if (rng.Uniform() < 0.5) {
      // Another contact point: on a finger that has one, or moved to a finger that has none.
      std::vector<int> with, without;
      for (int f = 0; f < num_fingers; ++f) (proposal.contact[f] >= 0 ? with : without).push_back(f);
      const int f = with[rng.UniformInt(static_cast<int>(with.size()))];
      int to = f;
      if (!without.empty() && rng.Uniform() < 0.3) {
        to = without[rng.UniformInt(static_cast<int>(without.size()))];
        proposal.contact[f] = -1;
      }
      proposal.contact[to] = rng.UniformInt(static_cast<int>(hand.fingers()[to].size()));
    } else {
      Eigen::VectorXd q = annealer.maps().FromParameters(model, proposal.v, proposal.quat, proposal.u);
      q.tail(model.NumDof()) = JoltJoints(model, q.tail(model.NumDof()), 0.5 * o.joint_noise, rng);
      q.segment<3>(kPoseTranslation) += 0.003 * RandomDirection(rng);
      annealer.maps().ToParameters(model, q, &proposal.v, proposal.quat, &proposal.u);
    }
    result.solver_iterations += annealer.Solve(&proposal);
    if (proposal.energy < state.energy || rng.Uniform() < std::exp(-(proposal.energy - state.energy) / temperature)) {
      state = proposal;
    }
    if (state.energy < best.energy) best = state;
    temperature *= o.cooling;
  }

  result.q = annealer.maps().FromParameters(model, best.v, best.quat, best.u);
  const auto T = LinkTransforms(model, result.q);
  for (size_t f = 0; f < best.contact.size(); ++f) {
    if (best.contact[f] < 0) continue;
    const auto& c = hand.fingers()[f][best.contact[f]];
    result.contacts.push_back(T[c.link] * c.p_link);
  }
  result.energy = MeasureGrasp(hand, object, result.q, result.contacts, o);
  result.energy.total = best.energy;
  GateGrasp(model, o, &result);
  result.gated = result.rejection.empty();
  if (result.gated) {
    result.test = RunShakeTest(hand.sim_hand(), object.sim, result.q, sim);
    result.kept = result.test.success;
    if (!result.kept) {
      result.rejection = "shake test: " + result.test.failure;
      const std::string name = FailureCauseName(result.test.cause);
      result.cause = "shake test: " + (name.empty() ? std::string("other") : name);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace geomatch
