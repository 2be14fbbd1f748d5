// geomatch hand-info: what a hand is made of (links, joints, limits, rest pose) and how far apart
// its keypoints can get.
#include <iomanip>
#include <iostream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "core/data/catalog.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/keypoint_reach.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {
namespace {

nlohmann::json HandJson(const HandModel& hand) {
  nlohmann::json j;
  j["name"] = hand.name();
  j["urdf"] = hand.urdf_path().string();
  j["num_links"] = hand.links().size();
  j["num_dof"] = hand.NumDof();
  j["rest_fraction"] = hand.profile().rest_fraction;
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

void PrintHand(const HandModel& hand) {
  std::cout << "hand " << hand.name() << "  (" << hand.urdf_path().string() << ")\n"
            << "  links " << hand.links().size() << ", joints " << hand.joints().size()
            << ", DOF " << hand.NumDof() << ", pose size " << PoseSize(hand) << "\n";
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
  TriMesh merged;
  for (const Link& link : hand.links()) {
    for (const Visual& v : link.visuals) Append(merged, v.mesh);
  }
  std::cout << "  visual triangles " << merged.NumFaces() << "\n";
  const auto keypoint_file = DefaultKeypointFile(hand);
  if (!keypoint_file) return;
  // What prediction's reach test uses: how near and how far apart each pair of keypoints can be.
  const KeypointReach reach = ComputeKeypointReach(hand, LoadKeypoints(*keypoint_file, hand));
  std::cout << "  keypoint reach, cm (min-max over the joint space; " << keypoint_file->string() << "):\n     ";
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
  cmd->add_option("hand", hand, "hand name (see 'geomatch hands') or URDF file")->required();
  cmd->add_flag("--json", json, "print JSON instead of text");
  std::string* data = AddDataOption(cmd);
  cmd->callback([data] {
    const HandModel model = LoadHand(hand, ResolveDataRoot(*data));
    if (json) {
      std::cout << HandJson(model).dump(2) << "\n";
    } else {
      PrintHand(model);
    }
  });
}

}  // namespace geomatch::app
