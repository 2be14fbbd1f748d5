#include "core/formats/joint_grasps_file.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/json_io.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

namespace fs = std::filesystem;
constexpr double kRotationTolerance = 1e-6;    // orthonormality and determinant of a given matrix
constexpr double kQuaternionTolerance = 1e-3;  // |q| - 1: a rounded quaternion still reads
constexpr double kCouplingTolerance =
    1e-6;  // rad (m): a coupled joint given beside its actuated one

// Reads one grasp with errors that name the file and the grasp.
class GraspReader {
 public:
  GraspReader(const fs::path& path, size_t i)
      : path_(path), where_("grasp " + std::to_string(i) + ": ") {}
  [[noreturn]] void Fail(const std::string& what) const { ThrowFileError(path_, where_ + what); }

  double Number(const nlohmann::json& v, const std::string& name) const {
    if (!v.is_number()) Fail(name + " is not a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(name + " is not finite");
    return x;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> Vector(const nlohmann::json& v, const std::string& name) const {
    if (!v.is_array() || v.size() != N) Fail(name + " must list " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> out;
    for (int k = 0; k < N; ++k) out[k] = Number(v[k], name + "[" + std::to_string(k) + "]");
    return out;
  }
  Eigen::Matrix3d Rotation(const nlohmann::json& base) const {
    const bool matrix = base.contains("rotation"), quaternion = base.contains("quaternion");
    if (matrix == quaternion)
      Fail("base needs one of \"rotation\" (3x3) and \"quaternion\" ([w, x, y, z])");
    if (quaternion) {
      const Eigen::Vector4d q = Vector<4>(base["quaternion"], "base.quaternion");
      if (std::abs(q.norm() - 1) > kQuaternionTolerance)
        Fail("base.quaternion is not of unit length");
      return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    }
    const nlohmann::json& rows = base["rotation"];
    if (!rows.is_array() || rows.size() != 3) Fail("base.rotation must be 3 rows of 3 numbers");
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      R.row(r) = Vector<3>(rows[r], "base.rotation[" + std::to_string(r) + "]").transpose();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
            kRotationTolerance ||
        std::abs(R.determinant() - 1) > kRotationTolerance) {
      Fail("base.rotation is not a rotation (orthonormal, determinant 1)");
    }
    return R;
  }

  JointGrasp Read(const nlohmann::json& j) const {
    if (!j.is_object()) Fail("is not an object");
    JointGrasp g;
    if (!j.contains("object") || !j["object"].is_string()) Fail("needs an \"object\" name");
    g.object = j["object"].get<std::string>();
    if (!j.contains("base") || !j["base"].is_object())
      Fail("needs a \"base\" with translation and rotation");
    const nlohmann::json& base = j["base"];
    if (base.contains("link")) {
      if (!base["link"].is_string()) Fail("base.link is not a link name");
      g.base_link = base["link"].get<std::string>();
    }
    if (!base.contains("translation")) Fail("base needs a \"translation\" [x, y, z]");
    g.T_world_base.translation() = Vector<3>(base["translation"], "base.translation");
    g.T_world_base.linear() = Rotation(base);
    if (!j.contains("joints") || !j["joints"].is_object())
      Fail("needs \"joints\": {\"<name>\": value, ...}");
    for (const auto& [name, value] : j["joints"].items()) {
      g.joints.emplace_back(name, Number(value, "joint '" + name + "'"));
    }
    return g;
  }

 private:
  const fs::path& path_;
  std::string where_;
};

std::string JointList(const HandModel& hand) {
  std::string names;
  for (const Joint& j : hand.joints()) {
    if (j.Moves()) names += (names.empty() ? "" : ", ") + j.name;
  }
  return names;
}

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw Error(where + ": " + what);
}

}  // namespace

JointGraspsFile ReadJointGraspsFile(const fs::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object()) ThrowFileError(path, "expected {\"hand\": ..., \"grasps\": [...]}");
  if (!j.contains("hand") || !j["hand"].is_string())
    ThrowFileError(path, "needs a \"hand\" name or URDF");
  if (!j.contains("grasps") || !j["grasps"].is_array())
    ThrowFileError(path, "needs a \"grasps\" list");
  if (j["grasps"].empty()) ThrowFileError(path, "no grasps in the file");
  JointGraspsFile file;
  file.hand = j["hand"].get<std::string>();
  for (size_t i = 0; i < j["grasps"].size(); ++i)
    file.grasps.push_back(GraspReader(path, i).Read(j["grasps"][i]));
  return file;
}

void WriteJointGraspsFile(const fs::path& path, const JointGraspsFile& file) {
  // Ordered: joints stay in the hand's order (nlohmann's default object sorts its keys).
  using Json = nlohmann::ordered_json;
  Json grasps = Json::array();
  for (const JointGrasp& g : file.grasps) {
    const Eigen::Matrix3d R = g.T_world_base.linear();
    const Eigen::Vector3d t = g.T_world_base.translation();
    Json base = Json::object();
    if (!g.base_link.empty()) base["link"] = g.base_link;
    base["translation"] = {t.x(), t.y(), t.z()};
    base["rotation"] = Json::array();
    for (int r = 0; r < 3; ++r) base["rotation"].push_back({R(r, 0), R(r, 1), R(r, 2)});
    Json joints = Json::object();
    for (const auto& [name, value] : g.joints) joints[name] = value;
    Json entry = Json::object();
    entry["object"] = g.object;
    entry["base"] = std::move(base);
    entry["joints"] = std::move(joints);
    grasps.push_back(std::move(entry));
  }
  Json j = Json::object();
  j["hand"] = file.hand;
  j["grasps"] = std::move(grasps);
  WriteTextAtomically(path, j.dump(2) + "\n");
}

GraspEntry JointGraspToEntry(const HandModel& hand, const std::string& hand_ref,
                             const JointGrasp& grasp, const std::string& where) {
  auto fail = [&](const std::string& what) { Fail(where, what); };
  std::map<std::string, int> index;  // joint name -> joint
  for (size_t k = 0; k < hand.joints().size(); ++k)
    index[hand.joints()[k].name] = static_cast<int>(k);
  std::map<int, double> given;
  for (const auto& [name, value] : grasp.joints) {
    const auto it = index.find(name);
    if (it == index.end())
      Fail(where, "unknown joint '" + name + "' (hand '" + hand.name() +
                      "' has: " + JointList(hand) + ")");
    if (!hand.joints()[it->second].Moves())
      fail("joint '" + name + "' is fixed and takes no value");
    if (!given.emplace(it->second, value).second) fail("joint '" + name + "' is given twice");
  }
  Eigen::VectorXd joints(hand.NumDof());
  for (int d = 0; d < hand.NumDof(); ++d) {
    const auto it = given.find(hand.DofJoint(d));
    if (it == given.end())
      Fail(where, "missing actuated joint '" + hand.joints()[hand.DofJoint(d)].name + "'");
    joints[d] = it->second;
  }
  for (const auto& [k, value] : given) {
    const Joint& joint = hand.joints()[k];
    if (!joint.Coupled()) continue;
    const double expected =
        joint.coupling.multiplier * joints[joint.coupling.dof] + joint.coupling.offset;
    if (std::abs(value - expected) > kCouplingTolerance) {
      char text[96];
      std::snprintf(text, sizeof text, " is %.6g, but its coupling to '%s' makes it %.6g", value,
                    hand.joints()[hand.DofJoint(joint.coupling.dof)].name.c_str(), expected);
      fail("coupled joint '" + joint.name + "'" + text);
    }
  }
  Eigen::Isometry3d T_world_root = grasp.T_world_base;
  if (!grasp.base_link.empty()) {
    const int link = hand.LinkIndex(grasp.base_link);
    if (link < 0) fail("unknown base link '" + grasp.base_link + "' of hand '" + hand.name() + "'");
    // Where the base link sits relative to the root at these joint values.
    const Eigen::Isometry3d T_root_link =
        LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), joints))[link];
    T_world_root = grasp.T_world_base * T_root_link.inverse();
  }
  GraspEntry entry;
  entry.hand = hand_ref;
  entry.object = grasp.object;
  entry.q = MakePose(hand, T_world_root, joints);
  try {
    CheckPose(hand, entry.q);
  } catch (const Error& e) {
    fail(e.what());
  }
  return entry;
}

JointGrasp EntryToJointGrasp(const HandModel& hand, const GraspEntry& entry) {
  CheckPose(hand, entry.q);
  JointGrasp g;
  g.object = entry.object;
  g.T_world_base = BaseTransform(entry.q);
  for (const Joint& joint : hand.joints()) {
    if (joint.Moves()) g.joints.emplace_back(joint.name, JointValue(joint, entry.q));
  }
  return g;
}

}  // namespace geomatch
