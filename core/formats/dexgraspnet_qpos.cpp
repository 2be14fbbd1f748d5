#include "core/formats/dexgraspnet_qpos.h"

#include <array>
#include <cmath>

#include "core/common/error.h"

namespace geomatch {
namespace {

struct JointMap {
  const char* dexgraspnet;
  const char* urdf;
  double sign;  // -1 where the two models' axes point opposite ways
};

// From the two models' joint axes: MJCF knuckles turn about +y where the URDF's FFJ4 and MFJ4 turn
// about -y; its thumb's last two joints about +y where the URDF's THJ2 turns about -y and THJ1
// (frame turned -90 degrees about z) about -y too.
constexpr std::array<JointMap, 22> kShadowJoints = {{
    {"robot0:FFJ3", "FFJ4", -1}, {"robot0:FFJ2", "FFJ3", 1},  {"robot0:FFJ1", "FFJ2", 1},
    {"robot0:FFJ0", "FFJ1", 1},  {"robot0:MFJ3", "MFJ4", -1}, {"robot0:MFJ2", "MFJ3", 1},
    {"robot0:MFJ1", "MFJ2", 1},  {"robot0:MFJ0", "MFJ1", 1},  {"robot0:RFJ3", "RFJ4", 1},
    {"robot0:RFJ2", "RFJ3", 1},  {"robot0:RFJ1", "RFJ2", 1},  {"robot0:RFJ0", "RFJ1", 1},
    {"robot0:LFJ4", "LFJ5", 1},  {"robot0:LFJ3", "LFJ4", 1},  {"robot0:LFJ2", "LFJ3", 1},
    {"robot0:LFJ1", "LFJ2", 1},  {"robot0:LFJ0", "LFJ1", 1},  {"robot0:THJ4", "THJ5", 1},
    {"robot0:THJ3", "THJ4", 1},  {"robot0:THJ2", "THJ3", 1},  {"robot0:THJ1", "THJ2", -1},
    {"robot0:THJ0", "THJ1", -1},
}};
constexpr std::array<const char*, 6> kRootKeys = {"WRJTx", "WRJTy", "WRJTz",
                                                  "WRJRx", "WRJRy", "WRJRz"};
// The URDF's wrist, which DexGraspNet's hand does not have.
constexpr std::array<const char*, 2> kWristJoints = {"WRJ2", "WRJ1"};

}  // namespace

Eigen::Matrix3d EulerStaticXyz(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

JointGrasp DexGraspNetToJointGrasp(const std::map<std::string, double>& qpos,
                                   const std::string& object, const std::string& where) {
  auto value = [&](const std::string& key) {
    const auto it = qpos.find(key);
    if (it == qpos.end())
      throw Error(where + ": qpos has no '" + key + "' (not a DexGraspNet Shadow hand grasp?)");
    if (!std::isfinite(it->second)) throw Error(where + ": qpos '" + key + "' is not finite");
    return it->second;
  };
  size_t known = 0;
  for (const char* key : kRootKeys) known += qpos.count(key);
  for (const JointMap& j : kShadowJoints) known += qpos.count(j.dexgraspnet);
  if (known != qpos.size()) {
    for (const auto& [key, v] : qpos) {
      bool found = false;
      for (const char* k : kRootKeys) found = found || key == k;
      for (const JointMap& j : kShadowJoints) found = found || key == j.dexgraspnet;
      if (!found)
        throw Error(where + ": qpos has '" + key +
                    "', which is no joint of DexGraspNet's Shadow hand");
    }
  }
  JointGrasp g;
  g.object = object;
  g.base_link = kDexGraspNetBaseLink;
  g.T_world_base.translation() = Eigen::Vector3d(value("WRJTx"), value("WRJTy"), value("WRJTz"));
  g.T_world_base.linear() = EulerStaticXyz(value("WRJRx"), value("WRJRy"), value("WRJRz"));
  for (const char* wrist : kWristJoints) g.joints.emplace_back(wrist, 0.0);
  for (const JointMap& j : kShadowJoints)
    g.joints.emplace_back(j.urdf, j.sign * value(j.dexgraspnet));
  return g;
}

}  // namespace geomatch
