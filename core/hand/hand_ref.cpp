#include "core/hand/hand_ref.h"

namespace geomatch {
namespace fs = std::filesystem;

bool IsUrdfPath(const std::string& name_or_urdf) {
  return fs::path(name_or_urdf).extension() == ".urdf" || name_or_urdf.find('/') != std::string::npos;
}

namespace {

// An absolute URDF path as a file in `file`'s folder records it.
std::string PathRefFor(const fs::path& urdf, const fs::path& file) {
  const fs::path folder = fs::absolute(file).lexically_normal().parent_path();
  const fs::path relative = urdf.lexically_relative(folder);
  // A relative path must still contain a '/' to read back as a path ("./x.urdf" if needed).
  std::string rel = relative.string();
  if (!rel.empty() && rel.find('/') == std::string::npos) rel = "./" + rel;
  return !rel.empty() && rel.size() < urdf.string().size() ? rel : urdf.string();
}

}  // namespace

std::string HandRefFor(const HandModel& hand, const fs::path& file) {
  return IsUrdfPath(hand.ref()) ? PathRefFor(hand.ref(), file) : hand.ref();
}

std::string RebaseHandRef(const std::string& ref, const fs::path& from, const fs::path& to) {
  return IsUrdfPath(ref) ? PathRefFor(ResolveHandRef(ref, from), to) : ref;
}

std::string ResolveHandRef(const std::string& ref, const fs::path& file) {
  if (!IsUrdfPath(ref) || fs::path(ref).is_absolute()) return ref;
  return (fs::absolute(file).lexically_normal().parent_path() / ref).lexically_normal().string();
}

bool HandMatches(const std::string& ref, const fs::path& file, const HandModel& hand) {
  if (!IsUrdfPath(ref)) return ref == hand.name();
  std::error_code ec;
  return fs::equivalent(ResolveHandRef(ref, file), hand.urdf_path(), ec);
}

}  // namespace geomatch
