#include "core/formats/pose_file.h"

#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/hand/hand_ref.h"
#include "core/hand/kinematics.h"

namespace geomatch {

Eigen::VectorXd ReadPose(const std::filesystem::path& path, const HandModel& hand) {
  const nlohmann::json j = ReadJsonFile(path);
  const nlohmann::json* values = &j;
  if (j.is_object()) {
    if (j.contains("hand") && j["hand"].is_string() && !HandMatches(j["hand"].get<std::string>(), path, hand)) {
      ThrowFileError(path, "pose is for hand '" + j["hand"].get<std::string>() + "', not '" + hand.name() + "'");
    }
    if (!j.contains("q")) ThrowFileError(path, "pose needs a \"q\" array");
    values = &j["q"];
  }
  if (!values->is_array()) ThrowFileError(path, "\"q\" must be an array of numbers");
  if (static_cast<int>(values->size()) != PoseSize(hand)) {
    ThrowFileError(path, "pose has " + std::to_string(values->size()) + " values, hand '" + hand.name() +
                             "' needs " + std::to_string(PoseSize(hand)) + " (3 + 6 + " +
                             std::to_string(hand.NumDof()) + " joints)");
  }
  Eigen::VectorXd q(values->size());
  for (size_t i = 0; i < values->size(); ++i) {
    if (!(*values)[i].is_number()) ThrowFileError(path, "q[" + std::to_string(i) + "] is not a number");
    q[i] = (*values)[i].get<double>();
  }
  try {  // finite, near the origin, a rotation, joints within reach: as everywhere
    CheckPose(hand, q);
  } catch (const Error& e) {
    ThrowFileError(path, e.what());
  }
  return q;
}

void WritePose(const std::filesystem::path& path, const HandModel& hand, const Eigen::VectorXd& q) {
  WritePose(path, HandRefFor(hand, path), q);
}

void WritePose(const std::filesystem::path& path, const std::string& hand, const Eigen::VectorXd& q,
               const nlohmann::json& extra) {
  nlohmann::json j = extra.is_object() ? extra : nlohmann::json::object();
  j["hand"] = hand;
  j["q"] = std::vector<double>(q.data(), q.data() + q.size());
  WriteJsonFileAtomically(path, j);
}

}  // namespace geomatch
