#pragma once
// A scene as glTF 2.0 through assimp's exporter, for viewers and other tools: every mesh a node
// of its own (named by MeshDraw::name, placed by its model matrix), every marker a small sphere,
// one material per colour. Points, lines, texts, rectangles and the grid are picture-only and
// not exported.
#include <cstddef>
#include <filesystem>

#include "render/scene.h"

namespace geomatch::render {

struct GltfSummary {
  int nodes = 0;      // mesh nodes: one per MeshDraw and per marker
  int materials = 0;  // distinct colours
  size_t triangles = 0;
};

// What ExportGltf writes for `scene`, without writing it.
GltfSummary SummarizeGltf(const Scene& scene);

// ".gltf" (JSON, with its buffer in <stem>.bin beside it) or ".glb" (one binary file), by the
// extension. Written into a temporary folder beside `path` and renamed into place, so a failure
// leaves nothing half-written. Throws geomatch::Error naming the file.
GltfSummary ExportGltf(const Scene& scene, const std::filesystem::path& path);

}  // namespace geomatch::render
