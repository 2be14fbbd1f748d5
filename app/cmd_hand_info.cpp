// geomatch hand-info: what a hand is made of (links, joints, limits, couplings, rest pose), how
// narrow and wide it closes, how far apart its keypoints can get, and warnings for what would
// stop it from being annotated or grasping.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/hand_info_parts.h"
#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/data/catalog.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_checks.h"
#include "core/hand/keypoint_reach.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {
namespace {

std::optional<KeypointSet> Keypoints(const HandModel& hand, const std::string& given) {
  if (!given.empty()) return LoadKeypoints(given, hand);
  if (const auto file = DefaultKeypointFile(hand)) return LoadKeypoints(*file, hand);
  return std::nullopt;
}

nlohmann::json HandJson(const HandModel& hand, const HandCheck& check,
                        const CollisionMatrix* matrix) {
  nlohmann::json j;
  j["name"] = hand.name();
  j["urdf"] = hand.urdf_path().string();
  j["num_links"] = hand.links().size();
  j["num_dof"] = hand.NumDof();
  j["num_coupled"] = check.coupled;
  j["min_aperture_m"] = check.min_aperture_m;
  j["max_aperture_m"] = check.max_aperture_m;
  if (check.aperture_links.first >= 0) {
    j["aperture_links"] = {hand.links()[check.aperture_links.first].name, hand.links()[check.aperture_links.second].name};
  }
  j["warnings"] = check.warnings;
  j["rest_fraction"] = hand.profile().rest_fraction;
  j["mimic_limits"] = MimicLimitsName(hand.profile().mimic_limits);
  j["collision_matrix"] = matrix ? CollisionMatrixJson(hand, *matrix) : nlohmann::json(nullptr);
  j["linkages"] = nlohmann::json::array();
  for (const LinkageGap& g : check.linkages) {
    j["linkages"].push_back({{"links", {hand.links()[g.a].name, hand.links()[g.b].name}},
                             {"rest_gap_m", g.rest_gap},
                             {"max_gap_m", g.max_gap},
                             {"at_fraction", g.at_fraction}});
  }
  j["links"] = nlohmann::json::array();
  for (const Link& link : hand.links()) {
    int faces = 0;
    for (const Visual& v : link.visuals) faces += v.mesh.NumFaces();
    j["links"].push_back({{"name", link.name}, {"visuals", link.visuals.size()}, {"faces", faces}});
  }
  j["joints"] = nlohmann::json::array();
  const Eigen::VectorXd rest = hand.RestJoints();
  const std::vector<bool> wrist = hand.WristDofs();
  for (const Joint& joint : hand.joints()) {
    nlohmann::json jj = {{"name", joint.name},
                         {"type", JointTypeName(joint.type)},
                         {"parent", hand.links()[joint.parent_link].name},
                         {"child", hand.links()[joint.child_link].name}};
    if (joint.dof >= 0) {
      jj["dof"] = joint.dof;
      jj["lower"] = joint.lower;
      jj["upper"] = joint.upper;
      jj["rest"] = rest[joint.dof];
      jj["wrist"] = static_cast<bool>(wrist[joint.dof]);
      jj["urdf_lower"] = joint.urdf_lower;
      jj["urdf_upper"] = joint.urdf_upper;
    }
    if (joint.Coupled()) {
      jj["coupled"] = {{"joint", hand.joints()[hand.DofJoint(joint.coupling.dof)].name},
                       {"multiplier", joint.coupling.multiplier},
                       {"offset", joint.coupling.offset}};
    }
    if (!joint.mimic.joint.empty()) {
      jj["mimic"] = {{"joint", joint.mimic.joint},
                     {"multiplier", joint.mimic.multiplier},
                     {"offset", joint.mimic.offset}};
    }
    j["joints"].push_back(jj);
  }
  const Eigen::VectorXd q = RestPose(hand);
  j["rest_pose"] = std::vector<double>(q.data(), q.data() + q.size());
  return j;
}

void PrintHand(const HandModel& hand, const HandCheck& check, const std::optional<KeypointSet>& keypoints,
               const std::string& keypoint_source) {
  std::cout << "hand " << hand.name() << "  (" << hand.urdf_path().string() << ")\n"
            << "  links " << hand.links().size() << ", joints " << hand.joints().size()
            << ", DOF " << hand.NumDof() << " actuated + " << check.coupled << " coupled, pose size " << PoseSize(hand)
            << "\n";
  std::cout << "  actuated joints (MultiDex order):\n";
  const Eigen::VectorXd rest = hand.RestJoints();
  const std::vector<bool> wrist = hand.WristDofs();
  std::cout << std::fixed << std::setprecision(4);
  for (int d = 0; d < hand.NumDof(); ++d) {
    const Joint& joint = hand.joints()[hand.DofJoint(d)];
    std::cout << "    " << std::setw(2) << d << "  " << std::left << std::setw(28) << joint.name
              << std::right << std::setw(10) << JointTypeName(joint.type) << "  [" << std::setw(8)
              << joint.lower << ", " << std::setw(8) << joint.upper << "]  rest " << std::setw(8)
              << rest[d];
    if (!joint.mimic.joint.empty()) std::cout << "  (mimics " << joint.mimic.joint << ")";
    if (wrist[d]) std::cout << "  wrist (the shake test's refinement leaves it)";
    std::cout << "\n";
  }
  if (check.coupled > 0) {
    std::cout << "  coupled joints (mimic; they follow their actuated joint and are not in the pose):\n";
    for (const Joint& joint : hand.joints()) {
      if (!joint.Coupled()) continue;
      std::cout << "        " << std::left << std::setw(28) << joint.name << std::right << " = " << joint.coupling.multiplier
                << " x " << hand.joints()[hand.DofJoint(joint.coupling.dof)].name << " + " << joint.coupling.offset << "\n";
    }
  }
  if (std::isfinite(check.min_aperture_m)) {
    std::cout << std::setprecision(1) << "  aperture (" << hand.links()[check.aperture_links.first].name << " to "
              << hand.links()[check.aperture_links.second].name << ", over the joint space): " << 1000 * check.min_aperture_m << " to " << 1000 * check.max_aperture_m << " mm\n"
              << std::setprecision(4);
  }
  if (!check.independent_mimics.empty()) {
    std::cout << "  mimic joints kept as independent DOFs (the data set's pose layout; a profile with \"mimic\": "
                 "\"coupled\" couples them):";
    for (int d : check.independent_mimics) std::cout << " " << hand.joints()[hand.DofJoint(d)].name;
    std::cout << "\n";
  }
  for (const std::string& w : check.warnings) std::cout << "  warning: " << w << "\n";
  TriMesh merged;
  for (const Link& link : hand.links()) {
    for (const Visual& v : link.visuals) Append(merged, v.mesh);
  }
  std::cout << "  visual triangles " << merged.NumFaces() << "\n";
  if (!keypoints) return;
  // What prediction's reach test uses: how near and how far apart each pair of keypoints can be.
  const KeypointReach reach = ComputeKeypointReach(hand, *keypoints);
  std::cout << "  keypoint reach, cm (min-max over the joint space; " << keypoint_source << "):\n     ";
  for (int j = 0; j < kNumKeypoints; ++j) std::cout << std::setw(11) << j;
  std::cout << std::setprecision(1) << "\n";
  for (int i = 0; i < kNumKeypoints; ++i) {
    std::cout << "    " << i;
    for (int j = 0; j < kNumKeypoints; ++j) {
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(1) << 100 * reach.min_m(i, j) << "-" << 100 * reach.max_m(i, j);
      std::cout << std::setw(11) << (i == j ? std::string("-") : cell.str());
    }
    std::cout << "\n";
  }
}

}  // namespace

void AddHandInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("hand-info", "Show a hand's links, joints, limits and rest pose");
  static std::string hand;
  static bool json = false;
  static std::string keypoint_file, sweep;
  cmd->add_option("hand", hand, "hand name (see 'geomatch hands') or URDF file")->required();
  cmd->add_flag("--json", json, "print JSON instead of text");
  cmd->add_option("--keypoints", keypoint_file, "keypoint file to check (default: the hand's own, if it has one)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--sweep", sweep,
                  "PNG: the hand at five poses from its lower to its upper limits (across the "
                  "closing motion and iso), overlapping checked link pairs and torn linkages in "
                  "red");
  std::string* collisions = AddCollisionsOption(cmd);
  std::string* data = AddDataOption(cmd);
  cmd->callback([data, collisions] {
    if (!sweep.empty()) PrepareOutput(sweep);
    const HandModel model = LoadHand(hand, ResolveDataRoot(*data));
    const std::optional<KeypointSet> keypoints = Keypoints(model, keypoint_file);
    // A hand of bare links (no meshes, no primitives) has nothing to collide or draw.
    const bool geometry = std::any_of(model.links().begin(), model.links().end(), [](const Link& l) {
      return std::any_of(l.visuals.begin(), l.visuals.end(), [](const Visual& v) { return v.mesh.NumFaces() > 0; });
    });
    if (!geometry && !sweep.empty()) throw Error(hand + ": the hand has no link geometry to draw (--sweep)");
    std::optional<CollisionMatrix> matrix;
    if (geometry) matrix = HandCollisionMatrix(model, *collisions);
    const HandCheck check = CheckHand(model, keypoints);
    if (json) {
      std::cout << HandJson(model, check, matrix ? &*matrix : nullptr).dump(2) << "\n";
    } else {
      const auto file = DefaultKeypointFile(model);
      PrintHand(model, check, keypoints, !keypoint_file.empty() ? keypoint_file : file ? file->string() : "");
      if (matrix) {
        PrintCollisionMatrix(model, *matrix);
      } else {
        std::cout << "  self-collision matrix: none (no link has geometry)\n";
      }
    }
    if (!sweep.empty()) {
      WriteSweep(model, check, *matrix, sweep);
      if (!json) std::cout << "  sweep -> " << sweep << "\n";
    }
  });
}

}  // namespace geomatch::app
