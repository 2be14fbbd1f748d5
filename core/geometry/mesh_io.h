#pragma once
// Mesh files: loading through assimp (STL, OBJ, DAE, PLY and whatever else assimp reads) and
// writing the simple formats the project authors itself (OBJ, binary STL).
#include <filesystem>

#include "core/geometry/tri_mesh.h"

namespace geomatch {

struct MeshLoadOptions {
  // Merge identical vertices. Off keeps the file's raw corner order (for binary STL: vertex k is
  // corner k%3 of triangle k/3), which contact-candidate index files refer to.
  bool merge_vertices = true;
};

// Loads every triangle of every mesh in the file (node transforms applied), in the file's units
// (the project's files and the data set are in metres). Throws geomatch::Error naming the file
// when it is missing, unreadable, has no triangles, or has non-finite vertices.
TriMesh LoadMesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

// Writers go through a temporary file and rename, so a failed write leaves nothing behind.
void WriteObj(const std::filesystem::path& path, const TriMesh& mesh);
void WriteBinaryStl(const std::filesystem::path& path, const TriMesh& mesh);

}  // namespace geomatch
