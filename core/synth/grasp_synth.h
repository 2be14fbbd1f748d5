#pragma once
// Grasp synthesis for any URDF hand on any object mesh, in the style of DFC / DexGraspNet:
// minimise an energy over the hand pose q,
//   E = w_dis  sum_i sdf(c_i)^2                          contact points on the surface
//     + w_fc   |sum_i n_i|^2 + w_fc |sum_i (c_i - o) x n_i / s|^2   force closure (DFC's relaxed
//                                                        form: unit contact forces along the
//                                                        inward normals balance)
//     + w_pen  sum_j max(0, -sdf(p_j))^2                 hand surface points inside the object
//     + w_self sum_(a,b) max(0, r_a + r_b - |x_a - x_b|)^2   self-penetration of collision spheres
// with joints held within their limits by construction (core/ik/pose_variables.h). One contact
// c_i on each of a random subset (two or more) of the contact groups (the fingers and the
// palm) is drawn from that group's inward-facing surface points; n_i is the object's inward
// normal at c_i, o the object centre, s a length scale.
//
// Search: a random start around the object (the palm facing the surface from a random side,
// random roll and stand-off, joints near rest), then annealing rounds of basin hopping: each round
// solves the energy to a local minimum (Ceres Levenberg-Marquardt, exact Jacobians), then
// proposes a move (another contact point on one finger, or a jolt of the pose) accepted by the
// Metropolis rule at a falling temperature. Seeded: the same seed gives the same grasp.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/sdf_grid.h"
#include "core/geometry/surface_distance.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_cloud.h"
#include "core/hand/keypoints.h"
#include "core/ik/ik_solver.h"
#include "core/sim/shake.h"
#include "core/synth/collision_matrix.h"

namespace geomatch {

struct SynthOptions {
  int rounds = 8;             // annealing rounds: one local solve and one Metropolis move each
  int iterations = 100;       // Levenberg-Marquardt iterations per round
  double temperature = 2e-4;  // initial Metropolis temperature (energy units)
  double cooling = 0.6;       // temperature factor per round
  double w_distance = 1.0;
  double w_force_closure = 0.003;
  double torque_scale = 0.05;  // m: s in the torque term
  double w_penetration = 3.0;
  double w_self = 3.0;
  double stand_off_min = 0.005, stand_off_max = 0.03;  // m: start, keypoints' centroid outside the surface
  double joint_noise = 0.2;   // rad (or m x 0.1 for sliders): start joints around rest
  // m: contact candidates only within this distance (at rest) of a keypoint on the same finger
  // or the palm, so the keypoints are what touches and IK from predicted contacts can reproduce
  // the grasp; 0 = anywhere on the inward-facing surface of a finger or the palm.
  double keypoint_radius = 0;
  // Gates before the shake test (measured with the exact SurfaceDistance and all hand points).
  double max_contact_distance = 0.005;
  double max_penetration = 0.004;
  double max_self_penetration = 0.003;
};

// What synthesis needs about a hand, built once per hand.
class SynthHand {
 public:
  // The palm centre of `keypoints` orients the start; its link defines the fingers (the subtrees
  // of its child links). With options.keypoint_radius, a finger or the palm keeps only the
  // candidates near its keypoints (none: the group is dropped). Self-collision: the pairs
  // `matrix` checks, by default HandCollisionMatrix(hand) (cached; no override). Throws
  // geomatch::Error for a hand with no finger or no candidates.
  SynthHand(const HandModel& hand, const KeypointSet& keypoints, const SynthOptions& options = {},
            std::optional<CollisionMatrix> matrix = std::nullopt);
  ~SynthHand();
  struct Candidate {
    int link;
    Eigen::Vector3d p_link, n_link;  // link frame; n outward
  };
  const HandModel& hand() const { return hand_; }
  const KeypointSet& keypoints() const { return keypoints_; }
  const HandCloud& cloud() const { return sim_.cloud; }
  const HandCollision& collision() const { return sim_.collision; }
  const SimHand& sim_hand() const { return sim_; }  // the shake test's view of the hand
  // Contact candidates per finger.
  const std::vector<std::vector<Candidate>>& fingers() const { return fingers_; }
  // Self-collision spheres (coarse) and which link pairs may not touch: the matrix's checked ones.
  const HandCollision& self_spheres() const { return self_spheres_; }
  const CollisionMatrix& collision_matrix() const { return matrix_; }
  bool MayCollide(int link_a, int link_b) const { return may_collide_[link_a * num_links_ + link_b]; }
  const std::vector<std::pair<int, int>>& sphere_pairs() const { return sphere_pairs_; }
  const IkSolver& solver() const { return *solver_; }  // for the palm-facing start

 private:
  const HandModel& hand_;
  KeypointSet keypoints_;
  SimHand sim_;
  HandCollision self_spheres_;
  CollisionMatrix matrix_;
  std::vector<std::vector<Candidate>> fingers_;
  int num_links_ = 0;
  std::vector<char> may_collide_;
  std::vector<std::pair<int, int>> sphere_pairs_;  // self-collision sphere pairs that may collide
  std::unique_ptr<IkSolver> solver_;
};

// What synthesis needs about an object, built once per object (shared read-only by attempts).
struct SynthObject {
  SimObject sim;                      // mesh, volume, exact surface distance
  std::shared_ptr<const SdfGrid> sdf;  // smooth distance field for the optimiser
  Eigen::Vector3d centre;             // bounding-box centre, m
};
SynthObject MakeSynthObject(const std::string& name, TriMesh mesh);

struct SynthEnergy {
  double distance = 0;       // m: largest |sdf| of the contacts
  double force_closure = 0;  // |G 1| (dimensionless, DFC's relaxed residual)
  double penetration = 0;    // m: deepest hand point inside the object
  double self_penetration = 0;  // m: deepest overlap of two collision spheres
  std::pair<int, int> self_pair{-1, -1};  // the links of that overlap (checked pairs only)
  double total = 0;          // the optimiser's energy at the end
};

struct SynthCandidate {
  Eigen::VectorXd q;              // MultiDex layout
  SynthEnergy energy;
  std::vector<Eigen::Vector3d> contacts;  // world, on the hand
  bool gated = false;             // passed the gates (then the shake test ran)
  std::string rejection;          // why not kept: a gate, or the shake test's failure
  // The rejection's cause, for counting: "contact off the surface", "hand inside the object",
  // "links overlap: <link> / <link>", "shake test: <FailureCauseName>"; empty when kept.
  std::string cause;
  ShakeResult test;               // when gated
  bool kept = false;              // gated and held the shake test
  int solver_iterations = 0;
  double seconds = 0;             // wall time of the attempt, shake test included
};

// The gate measures of pose q with the given contact points (world), with the exact distance.
SynthEnergy MeasureGrasp(const SynthHand& hand, const SynthObject& object, const Eigen::VectorXd& q,
                         const std::vector<Eigen::Vector3d>& contacts, const SynthOptions& options = {});

// One attempt: start, anneal, gate, shake test. Deterministic in `seed`.
SynthCandidate SynthesizeGrasp(const SynthHand& hand, const SynthObject& object, uint64_t seed,
                               const SynthOptions& options = {},
                               const SimOptions& sim = ProtocolOptions(Protocol::kGenDexGrasp));

// The synthesis energy's local solve from a given pose (no annealing, no gates, no shake test):
// each contact group whose candidate nearest the object lies within `reach` (m) of its surface
// at q0 gets that candidate as its contact (the nearest two groups when fewer are that close), and
// the pose moves to the energy's nearest minimum: contacts onto the surface, their normals into
// force closure, the hand out of the object and out of itself. A pose step can end with it.
Eigen::VectorXd RefineGrasp(const SynthHand& hand, const SynthObject& object, const Eigen::VectorXd& q0,
                            double reach = 0.02, const SynthOptions& options = {});

// RefineGrasp of each pose (the commands' --refine), the hand and object prepared once;
// `seconds`, if given, receives each pose's solve time.
std::vector<Eigen::VectorXd> RefineGrasps(const HandModel& hand, const KeypointSet& keypoints,
                                          const std::string& object_name, const TriMesh& mesh,
                                          const std::vector<Eigen::VectorXd>& poses,
                                          std::vector<double>* seconds = nullptr);

// The seed of attempt `attempt` of `hand` on `object` under base seed `seed`.
uint64_t AttemptSeed(uint64_t seed, const std::string& hand, const std::string& object, int attempt);

}  // namespace geomatch
