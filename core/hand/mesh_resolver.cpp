#include "core/hand/mesh_resolver.h"

#include <algorithm>
#include <set>

#include "core/common/error.h"

namespace geomatch {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> Components(const fs::path& p) {
  std::vector<std::string> parts;
  for (const auto& c : p) {
    const std::string s = c.string();
    if (!s.empty() && s != "." && s != "/") parts.push_back(s);
  }
  return parts;
}

// Number of trailing components `file` shares with `ref` ("..": never matches).
size_t SharedSuffix(const std::vector<std::string>& file, const std::vector<std::string>& ref) {
  size_t n = 0;
  while (n < file.size() && n < ref.size() &&
         file[file.size() - 1 - n] == ref[ref.size() - 1 - n]) {
    ++n;
  }
  return n;
}

}  // namespace

MeshResolver::MeshResolver(const fs::path& urdf_path, std::vector<fs::path> extra_roots)
    : urdf_path_(urdf_path) {
  const fs::path dir = fs::absolute(urdf_path).parent_path();
  roots_ = std::move(extra_roots);
  roots_.push_back(dir);
  // Only the URDF's own folder and the given roots are scanned; ancestors are joined directly
  // (package:// references usually name the package folder above the URDF's folder).
  std::vector<fs::path> scan = roots_;
  fs::path up = dir;
  for (int i = 0; i < 3 && up.has_parent_path() && up.parent_path() != up; ++i) {
    up = up.parent_path();
    roots_.push_back(up);
  }
  std::set<fs::path> seen;
  constexpr size_t kMaxFiles = 20000;
  for (const fs::path& root : scan) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it.depth() > 6) it.disable_recursion_pending();
      if (it->is_regular_file(ec)) seen.insert(it->path().lexically_normal());
      if (seen.size() > kMaxFiles) break;
    }
  }
  files_.assign(seen.begin(), seen.end());
}

fs::path MeshResolver::Resolve(const std::string& reference) const {
  std::string ref = reference;
  if (ref.rfind("file://", 0) == 0) ref = ref.substr(7);
  if (ref.rfind("package://", 0) == 0) {
    ref = ref.substr(10);
    const size_t slash = ref.find('/');
    ref = slash == std::string::npos ? ref : ref.substr(slash + 1);  // drop the package name
  }
  const fs::path ref_path(ref);
  std::error_code ec;
  if (ref_path.is_absolute() && fs::is_regular_file(ref_path, ec)) return ref_path;

  const fs::path urdf_dir = fs::absolute(urdf_path_).parent_path();
  if (fs::is_regular_file(urdf_dir / ref_path, ec)) return (urdf_dir / ref_path).lexically_normal();
  for (const fs::path& root : roots_) {
    if (fs::is_regular_file(root / ref_path, ec)) return (root / ref_path).lexically_normal();
  }
  const std::vector<std::string> want = Components(ref_path.lexically_normal());
  if (!want.empty()) {
    const fs::path* best = nullptr;
    size_t best_shared = 0;
    for (const fs::path& file : files_) {
      const size_t shared = SharedSuffix(Components(file), want);
      if (shared > best_shared) {
        best = &file;
        best_shared = shared;
      }
    }
    if (best) return *best;
  }
  ThrowFileError(urdf_path_, "mesh '" + reference + "' not found (searched the URDF's folder and its mesh folders)");
}

}  // namespace geomatch
