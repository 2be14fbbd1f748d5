#pragma once
// The renderer's input: a scene as plain data (no core types), filled by the app from hands,
// objects, clouds and predictions, then drawn by Renderer::Render. Frame: world, z up, metres.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/colormap.h"

namespace geomatch::render {

struct Camera {
  Eigen::Vector3f eye{0.3f, -0.3f, 0.2f};
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  Eigen::Vector3f up = Eigen::Vector3f::UnitZ();
  float fov_y_deg = 35;
  float near_plane = 0.005f;
  float far_plane = 10;
};

// Triangle geometry shared between frames; the renderer keeps its GPU copy while the
// shared_ptr lives, so a scene rebuilt every frame uploads nothing new.
struct MeshGeometry {
  std::vector<float> positions;   // x y z per vertex
  std::vector<uint32_t> indices;  // 3 per triangle
  // r g b per vertex in [0, 1], interpolated over each triangle (a field painted on the surface),
  // or empty: the MeshDraw's colour.
  std::vector<float> colors;
};

struct MeshDraw {
  std::shared_ptr<const MeshGeometry> geometry;
  Eigen::Matrix4f model = Eigen::Matrix4f::Identity();  // geometry frame -> world
  Eigen::Vector4f color{0.7f, 0.7f, 0.72f, 1.0f};       // rgba, a < 1 is drawn transparent
  std::string name;  // what it is ("object", a link's name), for exported scenes; not drawn
};

// Points drawn as lit spheres; coloured by a scalar through a colormap, or by one colour.
struct PointSetDraw {
  std::vector<Eigen::Vector3f> positions;
  std::vector<float> scalars;  // empty, or one per point
  Colormap colormap = Colormap::kViridis;
  float scalar_min = 0, scalar_max = 1;
  Eigen::Vector4f color{0.2f, 0.5f, 0.9f, 1.0f};  // when scalars is empty
  float radius = 0.002f;                           // metres
};

// A marker sphere with an optional index label (keypoints, contacts).
struct MarkerDraw {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector4f color{0.95f, 0.2f, 0.2f, 1.0f};
  float radius = 0.005f;
  std::string label;  // drawn next to the marker, on top
  // Also drawn as a ring over everything else (a pass without depth test), so a marker behind
  // a mesh still shows where it is.
  bool outline_hidden = false;
};

struct LineSetDraw {
  std::vector<Eigen::Vector3f> points;  // pairs: segment i is points[2i] -> points[2i+1]
  Eigen::Vector4f color{0.1f, 0.1f, 0.1f, 1.0f};
};

struct ColorBarDraw {
  std::string title;
  Colormap colormap = Colormap::kViridis;
  float min = 0, max = 1;
};

struct TextDraw {
  std::string text;
  Eigen::Vector2f pixel{10, 10};  // top-left corner, pixels from the image's top-left
  Eigen::Vector4f color{0.1f, 0.1f, 0.1f, 1.0f};
  float scale = 2;
};

// A filled rectangle on top of the picture, under the texts (badges behind captions).
struct RectDraw {
  Eigen::Vector2f min{0, 0}, max{10, 10};  // pixels from the image's top-left
  Eigen::Vector4f color{1, 1, 1, 1};
};

struct Scene {
  Camera camera;
  Eigen::Vector4f background{0.96f, 0.96f, 0.97f, 1.0f};
  std::vector<MeshDraw> meshes;
  std::vector<PointSetDraw> points;
  std::vector<MarkerDraw> markers;
  std::vector<LineSetDraw> lines;
  std::vector<RectDraw> rects;
  std::vector<TextDraw> texts;
  std::optional<ColorBarDraw> colorbar;
  bool grid = true;  // ground grid under the scene's lowest point
};

// Axis-aligned bounds of everything drawable in the scene (meshes, points, markers, lines).
struct Bounds3f {
  Eigen::Vector3f min{1e30f, 1e30f, 1e30f};
  Eigen::Vector3f max{-1e30f, -1e30f, -1e30f};
  bool Empty() const { return min.x() > max.x(); }
  void Extend(const Eigen::Vector3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
};
Bounds3f SceneBounds(const Scene& scene);

}  // namespace geomatch::render
