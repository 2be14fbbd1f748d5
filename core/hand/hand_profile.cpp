#include "core/hand/hand_profile.h"

#include "core/common/data_paths.h"
#include "core/common/error.h"
#include "core/common/json_io.h"

namespace geomatch {

HandProfile LoadHandProfile(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  if (!j.is_object()) ThrowFileError(path, "hand profile must be a JSON object");
  HandProfile profile;
  profile.source = path;
  try {
    for (const auto& [key, value] : j.items()) {
      if (key == "rest_fraction") {
        profile.rest_fraction = value.get<double>();
      } else if (key == "obj_up_axis") {
        profile.obj_up_axis = value.get<std::string>();
      } else if (key == "ignore_visuals") {
        profile.ignore_visuals = value.get<std::vector<std::string>>();
      } else if (key == "keypoints") {
        profile.keypoints = value.get<std::string>();
      } else if (key == "mimic") {
        const std::string mode = value.get<std::string>();
        if (mode == "coupled") {
          profile.mimic = HandProfile::Mimic::kCoupled;
        } else if (mode == "independent") {
          profile.mimic = HandProfile::Mimic::kIndependent;
        } else {
          ThrowFileError(path, "mimic must be \"coupled\" or \"independent\", not \"" + mode + "\"");
        }
      } else if (key == "mimic_limits") {
        const std::string mode = value.get<std::string>();
        if (mode == "narrow") {
          profile.mimic_limits = HandProfile::MimicLimits::kNarrow;
        } else if (mode == "follow") {
          profile.mimic_limits = HandProfile::MimicLimits::kFollow;
        } else {
          ThrowFileError(path,
                         "mimic_limits must be \"narrow\" or \"follow\", not \"" + mode + "\"");
        }
      } else if (key != "comment") {
        ThrowFileError(path, "unknown key '" + key + "'");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    ThrowFileError(path, std::string("bad value: ") + e.what());
  }
  if (!(profile.rest_fraction >= 0 && profile.rest_fraction <= 1)) {
    ThrowFileError(path, "rest_fraction must be in [0, 1]");
  }
  if (profile.obj_up_axis != "z" && profile.obj_up_axis != "y") {
    ThrowFileError(path, "obj_up_axis must be \"z\" or \"y\"");
  }
  return profile;
}

HandProfile FindHandProfile(const std::string& name) {
  const std::filesystem::path path = AssetsDir() / "hand_profiles" / (name + ".json");
  if (std::filesystem::exists(path)) return LoadHandProfile(path);
  return HandProfile{};
}

std::filesystem::path ProfileBeside(const std::filesystem::path& urdf) {
  std::filesystem::path beside = urdf;
  return beside.replace_extension(".profile.json");
}

HandProfile FindHandProfile(const std::string& name, const std::filesystem::path& urdf) {
  const std::filesystem::path beside = ProfileBeside(urdf);
  std::error_code ec;
  if (std::filesystem::is_regular_file(beside, ec)) return LoadHandProfile(beside);
  return FindHandProfile(name);
}

const char* MimicLimitsName(HandProfile::MimicLimits limits) {
  return limits == HandProfile::MimicLimits::kFollow ? "follow" : "narrow";
}

}  // namespace geomatch
