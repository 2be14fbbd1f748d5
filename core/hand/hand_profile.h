#pragma once
// Per-hand settings that a URDF cannot express, authored by the project in
// assets/hand_profiles/<hand>.json. Every field has a default, so a new hand needs no profile.
#include <filesystem>
#include <string>
#include <vector>

namespace geomatch {

struct HandProfile {
  // Rest pose: every joint at lower + fraction * (upper - lower). The paper uses the middle.
  double rest_fraction = 0.5;
  // Up axis of the OBJ meshes: "z" (as the URDF expects) or "y" (exported Y-up, e.g. from
  // Blender; rotated +90 deg about x on load so they match the URDF's z-up frames).
  std::string obj_up_axis = "z";
  // Links whose visual geometry is not part of the hand (e.g. an arm-mount post): they stay in
  // the kinematic tree but get no meshes, so they are neither drawn nor sampled.
  std::vector<std::string> ignore_visuals;
  // What the URDF's <mimic> joints are. kCoupled: they follow their actuated joint and are not
  // part of the pose. kIndependent: each is a DOF of its own, as in the MultiDex data set's
  // poses (its ezgripper and barrett). kDefault: coupled, except for the data set's hands.
  enum class Mimic { kDefault, kCoupled, kIndependent };
  Mimic mimic = Mimic::kDefault;
  // What a coupled joint's own URDF limits do. kNarrow: the actuated joint's range shrinks so
  // that every joint coupled to it stays within its own limits (the URDF taken at its word).
  // kFollow: the coupled joint follows multiplier x value + offset over the actuated joint's whole
  // range and its own limits are ignored, for URDFs whose mimic limits contradict the multiplier
  // (e.g. [0, 0.8757] on a joint with multiplier -1, which narrowing leaves no range).
  enum class MimicLimits { kNarrow, kFollow };
  MimicLimits mimic_limits = MimicLimits::kNarrow;
  // Keypoint file (relative to the profile's folder), empty if the hand has none yet.
  std::string keypoints;
  std::filesystem::path source;  // the profile file, empty for defaults
};

// Reads `path`; throws geomatch::Error naming it on unknown keys or bad values.
HandProfile LoadHandProfile(const std::filesystem::path& path);
// The project's profile for hand `name` if assets/hand_profiles/<name>.json exists, else defaults.
HandProfile FindHandProfile(const std::string& name);
// The profile of a hand loaded from `urdf`: <urdf without .urdf>.profile.json beside it when that
// exists (a user's own hand, whose folder the project does not own), else FindHandProfile(name).
HandProfile FindHandProfile(const std::string& name, const std::filesystem::path& urdf);
// The profile file a user puts beside `urdf` (what FindHandProfile(name, urdf) reads first).
std::filesystem::path ProfileBeside(const std::filesystem::path& urdf);
const char* MimicLimitsName(HandProfile::MimicLimits limits);  // "narrow", "follow"

}  // namespace geomatch
