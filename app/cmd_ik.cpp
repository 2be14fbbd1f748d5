// geomatch ik: hand pose from predicted contacts (docs/PROTOCOL.md, "Inverse kinematics").
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/geometry/mesh_io.h"
#include "core/geometry/surface_distance.h"
#include "core/hand/kinematics.h"
#include "core/formats/pose_file.h"
#include "core/formats/contacts_file.h"
#include "core/ik/ik_solver.h"

namespace geomatch::app {
namespace {

struct IkArgs {
  std::string hand, object, contacts, keypoints, out;
  int restarts = 4;
  int max_iterations = 60;
  bool penetration = false;
  bool no_palm_starts = false;
};

nlohmann::json Rows(const Eigen::Matrix<double, Eigen::Dynamic, 3>& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) out.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return out;
}

void RunIk(const IkArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);
  const HandModel hand = LoadHand(a.hand, root);
  const ContactSet contacts = ReadContacts(a.contacts);
  if (!contacts.hand.empty() && !HandMatches(contacts.hand, a.contacts, hand)) {
    ThrowFileError(a.contacts, "contacts are for hand '" + contacts.hand + "', not '" + hand.name() + "'");
  }
  const std::filesystem::path keypoint_file = KeypointFileFor(hand, a.keypoints);
  const KeypointSet keypoints = LoadKeypoints(keypoint_file, hand);
  IkOptions options;
  options.restarts = a.restarts;
  options.max_iterations = a.max_iterations;
  options.penetration = a.penetration;
  options.palm_starts = !a.no_palm_starts;
  const IkSolver solver(hand, keypoints, options);

  IkProblem problem;
  if (contacts.has_normals) {
    problem = ContactProblem(contacts.points, contacts.normals);
  } else {
    problem.targets = contacts.points;
  }
  problem.weights = contacts.weights;
  std::optional<SurfaceDistance> surface;
  if (!a.object.empty()) {
    const std::filesystem::path mesh_path = ResolveObject(a.object, root);
    const TriMesh mesh = LoadMesh(mesh_path);
    problem.object_centre = Bounds(mesh).center();
    surface.emplace(mesh);
    problem.object_surface = &*surface;
  } else if (a.penetration) {
    throw Error("--penetration needs --object");
  }
  const IkResult r = solver.Solve(problem);
  const auto reached = KeypointPositions(hand, keypoints, LinkTransforms(hand, r.q));
  const Eigen::VectorXd errors = (reached - problem.targets).rowwise().norm();

  nlohmann::json extra;
  extra["ik"] = {{"rms_error_m", r.rms_error},
             {"max_error_m", r.max_error},
             {"keypoint_errors_m", std::vector<double>(errors.data(), errors.data() + errors.size())},
             {"max_penetration_m", r.max_penetration},
             {"iterations", r.iterations},
             {"starts", r.starts},
             {"best_start", r.best_start},
             {"seconds", r.seconds},
             {"termination", r.termination},
             {"penetration_term", a.penetration},
             {"targets", Rows(problem.targets)},
             {"keypoints", Rows(reached)},
             {"keypoint_file", keypoint_file.string()}};
  if (!a.object.empty()) extra["object"] = a.object;
  WritePose(a.out, HandRefFor(hand, a.out), r.q, extra);

  std::cout << std::fixed << std::setprecision(2) << "ik " << hand.name() << ": rms " << 1000 * r.rms_error
            << " mm, max " << 1000 * r.max_error << " mm";
  if (problem.object_surface) std::cout << ", deepest hand point " << 1000 * r.max_penetration << " mm inside";
  std::cout << "; " << r.iterations << " iterations over " << r.starts << " start(s), best " << r.best_start
            << ", " << std::setprecision(1) << 1000 * r.seconds << " ms (" << r.termination << ") -> " << a.out
            << "\n";
}

struct ContactsArgs {
  std::string hand, object, pose, keypoints, out;
  std::vector<double> direction = {0, 0, 1};
  double roll_deg = 0;
};


// Contacts a hand could be asked to reach: its keypoints at a pose (given, or the IK start
// facing the object from `direction`), each snapped to the nearest object surface point.
void MakeContacts(const ContactsArgs& a, const DataRoot& root) {
  PrepareOutput(a.out);
  const HandModel hand = LoadHand(a.hand, root);
  const KeypointSet keypoints = LoadKeypoints(KeypointFileFor(hand, a.keypoints), hand);
  const TriMesh mesh = LoadMesh(ResolveObject(a.object, root));
  const SurfaceDistance surface(mesh);
  const Eigen::Vector3d centre = Bounds(mesh).center();
  Eigen::VectorXd q;
  if (!a.pose.empty()) {
    q = ReadPose(a.pose, hand);
  } else {
    Eigen::Vector3d d(a.direction[0], a.direction[1], a.direction[2]);
    if (!d.allFinite() || d.norm() < 1e-9) throw Error("--direction must be a non-zero vector");
    q = IkSolver(hand, keypoints)
            .FacingPose(surface, centre, centre + d.normalized() * Bounds(mesh).diagonal().norm(), a.roll_deg * M_PI / 180);
  }
  ContactSet c;
  c.hand = HandRefFor(hand, a.out);
  c.object = a.object;
  c.has_normals = true;
  const Eigen::Matrix<double, Eigen::Dynamic, 3> at = KeypointPositions(hand, keypoints, LinkTransforms(hand, q));
  SnapToSurface(surface, at, &c.points, &c.normals);
  WriteContacts(a.out, c);
  std::cout << "contacts for " << hand.name() << " on " << a.object << " (keypoints snapped to the surface) -> "
            << a.out << "\n";
  std::cout << "keypoint distances to the surface, mm:" << std::fixed << std::setprecision(1);
  for (int k = 0; k < kNumKeypoints; ++k) std::cout << ' ' << 1000 * (at.row(k) - c.points.row(k)).norm();
  std::cout << "\n";
}

}  // namespace

void AddContactsCommand(CLI::App& app) {
  static ContactsArgs a;
  auto* cmd = app.add_subcommand(
      "contacts", "make IK test contacts: a hand's keypoints at a pose, snapped onto an object's surface");
  std::string* data = AddDataOption(cmd);
  cmd->add_option("--hand", a.hand, "hand name or URDF")->required();
  cmd->add_option("--object", a.object, "object name or mesh")->required();
  auto* q = cmd->add_option("--q", a.pose, "pose JSON whose keypoints to snap (default: the IK start pose)");
  cmd->add_option("--direction", a.direction, "without --q: the hand comes from this side of the object")
      ->expected(3)
      ->excludes(q);
  cmd->add_option("--roll", a.roll_deg, "without --q: roll about the approach axis, degrees")->excludes(q);
  cmd->add_option("--keypoints", a.keypoints, "keypoint JSON (default: the hand's bundled file)");
  cmd->add_option("-o,--out", a.out, "output contacts JSON")->required();
  cmd->callback([data] { MakeContacts(a, ResolveDataRoot(*data)); });
}

void AddIkCommand(CLI::App& app) {
  static IkArgs a;
  auto* cmd = app.add_subcommand("ik", "solve a hand pose that puts the keypoints on predicted contacts");
  std::string* data = AddDataOption(cmd);
  cmd->add_option("--hand", a.hand, "hand name or URDF")->required();
  cmd->add_option("--object", a.object, "object name or mesh (orients the start; needed by --penetration)");
  cmd->add_option("--contacts", a.contacts,
                  "contacts JSON: {\"contacts\": [[x,y,z] x6], \"normals\"?, \"flags\"?, \"weights\"?}")
      ->required();
  cmd->add_option("--keypoints", a.keypoints, "keypoint JSON (default: the hand's bundled file)");
  cmd->add_option("--restarts", a.restarts, "starts per approach, rolled about its axis")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_option("--max-iterations", a.max_iterations, "per start")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_flag("--penetration", a.penetration, "penalise hand surface points inside the object");
  cmd->add_flag("--no-palm-starts", a.no_palm_starts,
                "start only from the contacts' centroid approach, not also against the palm contact's normal");
  cmd->add_option("-o,--out", a.out, "output pose JSON (q in MultiDex order + diagnostics)")->required();
  cmd->callback([data] { RunIk(a, ResolveDataRoot(*data)); });
}

}  // namespace geomatch::app
