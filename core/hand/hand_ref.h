#pragma once
// How files name a hand, so that what one command writes the next can read: a hand found by name
// is recorded by name; a hand given as a URDF file by its path.
#include <filesystem>
#include <string>

#include "core/hand/hand_model.h"

namespace geomatch {

// A file records HandRefFor(hand, file): the hand's name when it was
// found by name, else its URDF path, relative to the file's folder when that is shorter than the
// absolute path. ResolveHandRef(ref, file) turns such a record back into what LoadHand takes;
// HandMatches says whether a record names `hand` (by name, or by the same URDF file).
std::string HandRefFor(const HandModel& hand, const std::filesystem::path& file);
std::string ResolveHandRef(const std::string& ref, const std::filesystem::path& file);
bool HandMatches(const std::string& ref, const std::filesystem::path& file, const HandModel& hand);
// A record read from `from` as `to` must write it (joining grasps files of different folders).
std::string RebaseHandRef(const std::string& ref, const std::filesystem::path& from, const std::filesystem::path& to);
// True when `name_or_urdf` is taken as a URDF path (ends in .urdf or contains a '/').
bool IsUrdfPath(const std::string& name_or_urdf);

}  // namespace geomatch
