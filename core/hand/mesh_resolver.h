#pragma once
// Finds the file a URDF mesh reference points at. Hand packages refer to their meshes in many
// ways (package://pkg/..., paths relative to the URDF, to a mesh folder, or to nothing that
// exists); one general search covers them all, with no per-hand rules:
//   1. absolute paths as given;
//   2. the reference (package:// prefix stripped) relative to the URDF's folder, then to each
//      search root and the URDF folder's ancestors;
//   3. a file below a scanned root whose path ends with the reference's trailing components
//      (longest match first), then one with the same file name.
#include <filesystem>
#include <string>
#include <vector>

namespace geomatch {

class MeshResolver {
 public:
  // Scanned: `extra_roots` (first) and the URDF's folder; joined directly: those and the URDF
  // folder's three nearest ancestors.
  MeshResolver(const std::filesystem::path& urdf_path,
               std::vector<std::filesystem::path> extra_roots = {});

  // Throws geomatch::Error "<urdf>: mesh '<ref>' not found ..." when nothing matches.
  std::filesystem::path Resolve(const std::string& reference) const;

 private:
  std::filesystem::path urdf_path_;
  std::vector<std::filesystem::path> roots_;
  std::vector<std::filesystem::path> files_;  // every file below the roots, sorted
};

}  // namespace geomatch
