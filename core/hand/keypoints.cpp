#include "core/hand/keypoints.h"

#include <cstdio>

#include "core/common/error.h"
#include "core/common/sanity.h"
#include "core/common/json_io.h"
#include "core/hand/kinematics.h"

namespace geomatch {
namespace {

LinkPoint ParseLinkPoint(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("link") || !j.contains("point")) {
    throw Error(where + ": needs \"link\" and \"point\"");
  }
  if (!j["link"].is_string()) throw Error(where + ": \"link\" must be a string");
  const auto& p = j["point"];
  if (!p.is_array() || p.size() != 3) throw Error(where + ": \"point\" must be [x, y, z]");
  LinkPoint out;
  out.link = j["link"].get<std::string>();
  for (int k = 0; k < 3; ++k) {
    if (!p[k].is_number()) throw Error(where + ": \"point\" has a non-number");
    out.p_link[k] = p[k].get<double>();
  }
  return out;
}

nlohmann::json ToJson(const LinkPoint& lp) {
  return {{"link", lp.link}, {"point", {lp.p_link.x(), lp.p_link.y(), lp.p_link.z()}}};
}

void ValidateLinkPoint(const LinkPoint& lp, const HandModel& hand, const std::string& where) {
  if (hand.LinkIndex(lp.link) < 0) {
    throw Error(where + ": unknown link '" + lp.link + "' for hand '" + hand.name() + "'");
  }
  if (!lp.p_link.allFinite()) throw Error(where + ": point has non-finite coordinates");
  if (!SaneCoordinates(lp.p_link)) throw Error(where + ": point is over 10 km from its link's origin");
}

// The link a fixed joint hangs `link` from, or -1.
int FixedParent(const HandModel& hand, int link) {
  const int j = hand.links()[link].parent_joint;
  return j >= 0 && hand.joints()[j].type == JointType::kFixed ? hand.joints()[j].parent_link : -1;
}

int RigidRoot(const HandModel& hand, int link) {
  while (FixedParent(hand, link) >= 0) link = FixedParent(hand, link);
  return link;
}

// The box, in `link`'s frame, around the visual meshes of the link and of every link fixed to it
// (one rigid body): where a point on that link's surface can be. Empty when none has a mesh.
Eigen::AlignedBox3d RigidBodyBox(const HandModel& hand, int link, const std::vector<Eigen::Isometry3d>& T) {
  Eigen::AlignedBox3d box;
  const int root = RigidRoot(hand, link);
  for (int l = 0; l < static_cast<int>(hand.links().size()); ++l) {
    if (RigidRoot(hand, l) != root) continue;
    for (const Visual& v : hand.links()[l].visuals) {
      const Eigen::Isometry3d to_link = T[link].inverse() * T[l] * v.T_link_visual;
      for (int k = 0; k < v.mesh.NumVertices(); ++k) box.extend(to_link * v.mesh.vertices.row(k).transpose());
    }
  }
  return box;
}

// A keypoint far from its link's body is a typo or a wrong frame (a point in millimetres, or in
// another link's frame), and IK would chase it: refused, with the distance.
void CheckOnBody(const LinkPoint& lp, const HandModel& hand, const std::vector<Eigen::Isometry3d>& T, const std::string& where) {
  const Eigen::AlignedBox3d box = RigidBodyBox(hand, hand.LinkIndex(lp.link), T);
  if (box.isEmpty()) return;  // a link without meshes: nothing to measure against
  const double off = box.exteriorDistance(lp.p_link);
  if (off > kMaxKeypointOffset) {
    char text[160];
    std::snprintf(text, sizeof text, ": point is %.0f mm outside the box of link '%s''s meshes (at most %.0f mm)",
                  1000 * off, lp.link.c_str(), 1000 * kMaxKeypointOffset);
    throw Error(where + text);
  }
}

}  // namespace

void ValidateKeypoints(const KeypointSet& set, const HandModel& hand, const std::string& where) {
  if (!set.hand.empty() && set.hand != hand.name()) {
    throw Error(where + ": keypoints are for hand '" + set.hand + "', not '" + hand.name() + "'");
  }
  if (set.keypoints.size() != kNumKeypoints) {
    throw Error(where + ": expected " + std::to_string(kNumKeypoints) + " keypoints, got " +
                std::to_string(set.keypoints.size()));
  }
  for (size_t i = 0; i < set.keypoints.size(); ++i) {
    ValidateLinkPoint(set.keypoints[i], hand, where + ": keypoint " + std::to_string(i));
  }
  if (set.palm_center) ValidateLinkPoint(*set.palm_center, hand, where + ": palm_center");
  const std::vector<Eigen::Isometry3d> T = LinkTransforms(hand, RestPose(hand));
  for (size_t i = 0; i < set.keypoints.size(); ++i) CheckOnBody(set.keypoints[i], hand, T, where + ": keypoint " + std::to_string(i));
  if (set.palm_center) CheckOnBody(*set.palm_center, hand, T, where + ": palm_center");
  // Each keypoint is its own contact: two at one spot (a click on an existing keypoint's sphere
  // used to stack a second one there) would make the network's two targets one.
  for (size_t i = 0; i < set.keypoints.size(); ++i) {
    for (size_t j = i + 1; j < set.keypoints.size(); ++j) {
      if (set.keypoints[i].link == set.keypoints[j].link &&
          (set.keypoints[i].p_link - set.keypoints[j].p_link).norm() < kMinKeypointSeparation) {
        throw Error(where + ": keypoints " + std::to_string(i) + " and " + std::to_string(j) + " are the same point (on '" +
                    set.keypoints[i].link + "', under 1 mm apart)");
      }
    }
  }
}

KeypointSet KeypointsFromJson(const nlohmann::json& j, const HandModel& hand, const std::string& where) {
  if (!j.is_object() || !j.contains("keypoints") || !j["keypoints"].is_array()) {
    throw Error(where + ": needs a \"keypoints\" array");
  }
  KeypointSet set;
  if (j.contains("hand")) {
    if (!j["hand"].is_string()) throw Error(where + ": \"hand\" must be a string");
    set.hand = j["hand"].get<std::string>();
  }
  for (size_t i = 0; i < j["keypoints"].size(); ++i) {
    set.keypoints.push_back(
        ParseLinkPoint(j["keypoints"][i], where + ": keypoint " + std::to_string(i)));
  }
  if (j.contains("palm_center")) set.palm_center = ParseLinkPoint(j["palm_center"], where + ": palm_center");
  ValidateKeypoints(set, hand, where);
  return set;
}

KeypointSet LoadKeypoints(const std::filesystem::path& path, const HandModel& hand) {
  return KeypointsFromJson(ReadJsonFile(path), hand, path.string());
}

nlohmann::json KeypointsToJson(const KeypointSet& set, const std::string& hand) {
  nlohmann::json j;
  j["hand"] = hand;
  j["keypoints"] = nlohmann::json::array();
  for (const auto& kp : set.keypoints) j["keypoints"].push_back(ToJson(kp));
  if (set.palm_center) j["palm_center"] = ToJson(*set.palm_center);
  return j;
}

void SaveKeypoints(const std::filesystem::path& path, const KeypointSet& set,
                   const HandModel& hand) {
  ValidateKeypoints(set, hand, path.string());
  const nlohmann::json j = KeypointsToJson(set, hand.name());
  WriteJsonFileAtomically(path, j);
}

Eigen::Matrix<double, Eigen::Dynamic, 3> KeypointPositions(
    const HandModel& hand, const KeypointSet& set,
    const std::vector<Eigen::Isometry3d>& T_world_links) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> out(set.keypoints.size(), 3);
  for (size_t i = 0; i < set.keypoints.size(); ++i) {
    const int link = hand.LinkIndex(set.keypoints[i].link);
    out.row(i) = (T_world_links[link] * set.keypoints[i].p_link).transpose();
  }
  return out;
}

}  // namespace geomatch
