#include "core/geometry/mesh_io.h"
#include "core/common/input_file.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <unordered_map>
#include <vector>

#include "core/common/atomic_file.h"
#include "core/common/error.h"
#include "core/common/sanity.h"

namespace geomatch {
namespace {

void CollectNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent,
                 TriMesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    TriMesh part;
    part.vertices.resize(mesh->mNumVertices, 3);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      part.vertices.row(v) << p.x, p.y, p.z;
    }
    int kept = 0;
    part.faces.resize(mesh->mNumFaces, 3);
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      part.faces.row(kept++) << static_cast<int>(face.mIndices[0]),
          static_cast<int>(face.mIndices[1]), static_cast<int>(face.mIndices[2]);
    }
    part.faces.conservativeResize(kept, 3);
    Append(out, part);
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) CollectNode(scene, node->mChildren[c], T, out);
}

// Merges vertices with bit-identical positions (assimp's JoinIdenticalVertices also compares
// normals and texture coordinates through a spatial sort, and costs more than the parse).
TriMesh MergeIdenticalVertices(const TriMesh& mesh) {
  struct Hash {
    size_t operator()(const std::array<double, 3>& p) const {
      size_t h = 0;
      for (double v : p) {
        uint64_t bits;
        std::memcpy(&bits, &v, 8);
        h = (h ^ bits) * 0x100000001B3ull;
      }
      return h;
    }
  };
  std::unordered_map<std::array<double, 3>, int, Hash> index;
  index.reserve(mesh.NumVertices());
  std::vector<int> remap(mesh.NumVertices());
  TriMesh out;
  out.vertices.resize(mesh.NumVertices(), 3);
  int kept = 0;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const std::array<double, 3> p = {mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2)};
    auto [it, inserted] = index.emplace(p, kept);
    if (inserted) out.vertices.row(kept++) = mesh.vertices.row(i);
    remap[i] = it->second;
  }
  out.vertices.conservativeResize(kept, 3);
  out.faces.resize(mesh.NumFaces(), 3);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int c = 0; c < 3; ++c) out.faces(f, c) = remap[mesh.faces(f, c)];
  }
  return out;
}

}  // namespace

TriMesh LoadMesh(const std::filesystem::path& path, const MeshLoadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowFileError(path, "mesh file not found");
  if (std::filesystem::is_directory(path, ec)) ThrowFileError(path, "is a folder, not a mesh");
  CheckInputFile(path, kMaxBinaryInputBytes);  // assimp would block on a FIFO
  if (std::filesystem::file_size(path, ec) == 0) ThrowFileError(path, "mesh file is empty");

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "unknown reason";
    ThrowFileError(path, "cannot read mesh: " + why);
  }
  TriMesh mesh;
  CollectNode(scene, scene->mRootNode, aiMatrix4x4(), mesh);
  if (mesh.Empty()) ThrowFileError(path, "mesh has no triangles");
  if (!mesh.vertices.allFinite()) ThrowFileError(path, "mesh has non-finite (NaN/Inf) vertices");
  if (!SaneCoordinates(mesh.vertices)) {
    ThrowFileError(path, "mesh has vertices over " + std::to_string(int(kMaxCoordinate)) + " m from the origin");
  }
  if (!(SurfaceArea(mesh) > 0)) ThrowFileError(path, "mesh has no triangle with area");
  return options.merge_vertices ? MergeIdenticalVertices(mesh) : mesh;
}

void WriteObj(const std::filesystem::path& path, const TriMesh& mesh) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "# written by geomatch\n" << std::setprecision(9);
    for (int i = 0; i < mesh.NumVertices(); ++i) {
      out << "v " << mesh.vertices(i, 0) << ' ' << mesh.vertices(i, 1) << ' '
          << mesh.vertices(i, 2) << '\n';
    }
    for (int f = 0; f < mesh.NumFaces(); ++f) {
      out << "f " << mesh.faces(f, 0) + 1 << ' ' << mesh.faces(f, 1) + 1 << ' '
          << mesh.faces(f, 2) + 1 << '\n';
    }
  });
}

void WriteBinaryStl(const std::filesystem::path& path, const TriMesh& mesh) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    std::array<char, 80> header{};
    std::strncpy(header.data(), "geomatch binary STL", header.size());
    out.write(header.data(), header.size());
    const uint32_t count = static_cast<uint32_t>(mesh.NumFaces());
    out.write(reinterpret_cast<const char*>(&count), 4);
    for (int f = 0; f < mesh.NumFaces(); ++f) {
      std::array<float, 12> values{};
      const Eigen::Vector3d n = FaceNormal(mesh, f);
      for (int k = 0; k < 3; ++k) values[k] = static_cast<float>(n[k]);
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 3; ++k) {
          values[3 + 3 * c + k] = static_cast<float>(mesh.vertices(mesh.faces(f, c), k));
        }
      }
      out.write(reinterpret_cast<const char*>(values.data()), sizeof(values));
      const uint16_t attr = 0;
      out.write(reinterpret_cast<const char*>(&attr), 2);
    }
  });
}

}  // namespace geomatch
