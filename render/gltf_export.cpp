#include "render/gltf_export.h"

#include <unistd.h>

#include <assimp/material.h>
#include <assimp/scene.h>
#include <algorithm>
#include <array>
#include <assimp/Exporter.hpp>
#include <cmath>
#include <map>
#include <memory>

#include "core/common/error.h"

namespace geomatch::render {
namespace {

namespace fs = std::filesystem;

// A unit icosphere (one subdivision of the icosahedron: 80 triangles), the shape of a marker.
const MeshGeometry& UnitSphere() {
  static const MeshGeometry sphere = [] {
    const float t = (1 + std::sqrt(5.0f)) / 2;
    std::vector<Eigen::Vector3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                      {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                      {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    const std::vector<std::array<uint32_t, 3>> faces = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    MeshGeometry g;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> middle;
    auto mid = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      if (const auto it = middle.find(key); it != middle.end()) return it->second;
      v.push_back((v[a] + v[b]) / 2);
      return middle[key] = static_cast<uint32_t>(v.size() - 1);
    };
    for (const auto& f : faces) {
      const uint32_t ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      for (const auto& tri : {std::array{f[0], ab, ca}, std::array{f[1], bc, ab},
                              std::array{f[2], ca, bc}, std::array{ab, bc, ca}}) {
        g.indices.insert(g.indices.end(), tri.begin(), tri.end());
      }
    }
    for (const Eigen::Vector3f& p : v) {
      const Eigen::Vector3f n = p.normalized();
      g.positions.insert(g.positions.end(), {n.x(), n.y(), n.z()});
    }
    return g;
  }();
  return sphere;
}

// Everything exported, as meshes with a model matrix, a colour and a name.
std::vector<MeshDraw> ExportedMeshes(const Scene& scene) {
  std::vector<MeshDraw> draws;
  for (const MeshDraw& m : scene.meshes) {
    if (m.geometry && !m.geometry->indices.empty()) draws.push_back(m);
  }
  const auto sphere =
      std::shared_ptr<const MeshGeometry>(&UnitSphere(), [](const MeshGeometry*) {});
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const MarkerDraw& marker = scene.markers[i];
    MeshDraw m;
    m.geometry = sphere;
    m.model.topLeftCorner<3, 3>() *= marker.radius;
    m.model.topRightCorner<3, 1>() = marker.position;
    m.color = marker.color;
    m.name = "marker " + (marker.label.empty() ? std::to_string(i) : marker.label);
    draws.push_back(m);
  }
  return draws;
}

using ColorKey = std::array<float, 4>;
ColorKey KeyOf(const Eigen::Vector4f& c) { return {c[0], c[1], c[2], c[3]}; }

std::map<ColorKey, unsigned> MaterialIndices(const std::vector<MeshDraw>& draws) {
  std::map<ColorKey, unsigned> materials;
  for (const MeshDraw& m : draws) materials.emplace(KeyOf(m.color), 0);
  unsigned k = 0;
  for (auto& [color, index] : materials) index = k++;
  return materials;
}

aiMesh* ToAiMesh(const MeshDraw& draw, unsigned material) {
  const MeshGeometry& g = *draw.geometry;
  auto* mesh = new aiMesh;
  mesh->mName = draw.name;
  mesh->mMaterialIndex = material;
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mNumVertices = static_cast<unsigned>(g.positions.size() / 3);
  mesh->mVertices = new aiVector3D[mesh->mNumVertices];
  for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
    mesh->mVertices[v] =
        aiVector3D(g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]);
  }
  if (g.colors.size() == g.positions.size()) {  // a painted field
    mesh->mColors[0] = new aiColor4D[mesh->mNumVertices];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      mesh->mColors[0][v] = aiColor4D(g.colors[3 * v], g.colors[3 * v + 1], g.colors[3 * v + 2], 1);
    }
  }
  mesh->mNumFaces = static_cast<unsigned>(g.indices.size() / 3);
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices =
        new unsigned[3]{g.indices[3 * f], g.indices[3 * f + 1], g.indices[3 * f + 2]};
  }
  return mesh;
}

aiMaterial* ToAiMaterial(const ColorKey& c, unsigned index) {
  auto* material = new aiMaterial;
  const aiString name("color " + std::to_string(index));
  material->AddProperty(&name, AI_MATKEY_NAME);
  const aiColor4D color(c[0], c[1], c[2], c[3]);
  material->AddProperty(&color, 1, AI_MATKEY_BASE_COLOR);
  material->AddProperty(&color, 1, AI_MATKEY_COLOR_DIFFUSE);
  const float opacity = c[3], metallic = 0, roughness = 0.7f;
  material->AddProperty(&opacity, 1, AI_MATKEY_OPACITY);
  material->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  material->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  return material;
}

std::unique_ptr<aiScene> ToAiScene(const std::vector<MeshDraw>& draws) {
  auto scene = std::make_unique<aiScene>();
  const auto materials = MaterialIndices(draws);
  scene->mNumMaterials = static_cast<unsigned>(materials.size());
  scene->mMaterials = new aiMaterial*[std::max<size_t>(1, materials.size())];
  if (materials.empty()) {  // the exporter wants one even for an empty scene
    scene->mNumMaterials = 1;
    scene->mMaterials[0] = ToAiMaterial({0.7f, 0.7f, 0.7f, 1}, 0);
  }
  for (const auto& [color, index] : materials)
    scene->mMaterials[index] = ToAiMaterial(color, index);
  scene->mNumMeshes = static_cast<unsigned>(draws.size());
  scene->mMeshes = new aiMesh*[draws.size()];
  scene->mRootNode = new aiNode("geomatch scene");
  scene->mRootNode->mNumChildren = static_cast<unsigned>(draws.size());
  scene->mRootNode->mChildren = new aiNode*[draws.size()];
  for (size_t i = 0; i < draws.size(); ++i) {
    scene->mMeshes[i] = ToAiMesh(draws[i], materials.at(KeyOf(draws[i].color)));
    auto* node = new aiNode(draws[i].name.empty() ? "mesh " + std::to_string(i) : draws[i].name);
    node->mParent = scene->mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{static_cast<unsigned>(i)};
    const Eigen::Matrix4f& M = draws[i].model;
    node->mTransformation =
        aiMatrix4x4(M(0, 0), M(0, 1), M(0, 2), M(0, 3), M(1, 0), M(1, 1), M(1, 2), M(1, 3), M(2, 0),
                    M(2, 1), M(2, 2), M(2, 3), M(3, 0), M(3, 1), M(3, 2), M(3, 3));
    scene->mRootNode->mChildren[i] = node;
  }
  return scene;
}

// Moves every file of `folder` into `destination`, the main file last (its buffers are in place
// before anything refers to them), and removes the folder.
void MoveInto(const fs::path& folder, const fs::path& main_file, const fs::path& destination) {
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().filename() != main_file.filename())
      fs::rename(entry.path(), destination / entry.path().filename());
  }
  fs::rename(folder / main_file.filename(), destination / main_file.filename());
  fs::remove(folder);
}

}  // namespace

GltfSummary SummarizeGltf(const Scene& scene) {
  const std::vector<MeshDraw> draws = ExportedMeshes(scene);
  GltfSummary s;
  s.nodes = static_cast<int>(draws.size());
  s.materials = static_cast<int>(MaterialIndices(draws).size());
  for (const MeshDraw& m : draws) s.triangles += m.geometry->indices.size() / 3;
  return s;
}

GltfSummary ExportGltf(const Scene& scene, const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext != ".gltf" && ext != ".glb")
    ThrowFileError(path, "a glTF file must end in .gltf or .glb");
  const std::vector<MeshDraw> draws = ExportedMeshes(scene);
  if (draws.empty()) ThrowFileError(path, "the scene has no meshes to export");
  const std::unique_ptr<aiScene> ai = ToAiScene(draws);
  const fs::path folder = fs::absolute(path).parent_path();
  const fs::path tmp =
      folder / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec) || ec)
    ThrowFileError(path, "cannot write here: " + ec.message());
  Assimp::Exporter exporter;
  const aiReturn done =
      exporter.Export(ai.get(), ext == ".glb" ? "glb2" : "gltf2", (tmp / path.filename()).string());
  try {
    if (done != aiReturn_SUCCESS)
      ThrowFileError(path, std::string("glTF export failed: ") + exporter.GetErrorString());
    MoveInto(tmp, path.filename(), folder);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ec);
    ThrowFileError(path, std::string("cannot write: ") + e.code().message());
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return SummarizeGltf(scene);
}

}  // namespace geomatch::render
