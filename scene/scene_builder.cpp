#include "scene/scene_builder.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/geometry/surface_field.h"

namespace geomatch::app {

namespace {

// The colour bar's range: the field's own, so the map's contrast uses the whole scale.
std::pair<float, float> FieldRange(const std::vector<float>& scalars) {
  const auto [lo, hi] = std::minmax_element(scalars.begin(), scalars.end());
  return {*lo, *hi > *lo ? *hi : *lo + 1};
}

std::shared_ptr<render::MeshGeometry> MakeGeometry(const TriMesh& mesh) {
  auto g = std::make_shared<render::MeshGeometry>();
  g->positions.resize(static_cast<size_t>(mesh.NumVertices()) * 3);
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    for (int k = 0; k < 3; ++k) g->positions[3 * i + k] = static_cast<float>(mesh.vertices(i, k));
  }
  g->indices.resize(static_cast<size_t>(mesh.NumFaces()) * 3);
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) g->indices[3 * f + k] = static_cast<uint32_t>(mesh.faces(f, k));
  }
  return g;
}

}  // namespace

std::shared_ptr<const render::MeshGeometry> ToGeometry(const TriMesh& mesh) { return MakeGeometry(mesh); }

Eigen::Vector4f LinkColor(int link) {
  // Two close shades of blue-grey so neighbouring links stay distinguishable.
  return link % 2 ? Eigen::Vector4f(0.47f, 0.56f, 0.70f, 1) : Eigen::Vector4f(0.58f, 0.65f, 0.76f, 1);
}

HandDrawable::HandDrawable(const HandModel& hand) {
  for (size_t l = 0; l < hand.links().size(); ++l) {
    for (const Visual& v : hand.links()[l].visuals) {
      parts_.push_back(
          {static_cast<int>(l), hand.links()[l].name, v.T_link_visual, ToGeometry(v.mesh)});
    }
  }
}

void HandDrawable::Draw(render::Scene& scene, const std::vector<Eigen::Isometry3d>& T_world_links,
                        float opacity, const std::vector<bool>* highlighted,
                        const Eigen::Vector4f& highlight) const {
  for (const Part& part : parts_) {
    render::MeshDraw draw;
    draw.geometry = part.geometry;
    draw.model = (T_world_links[part.link] * part.T_link_visual).matrix().cast<float>();
    const bool marked = highlighted && part.link < static_cast<int>(highlighted->size()) &&
                        (*highlighted)[part.link];
    draw.color = marked ? highlight : LinkColor(part.link);
    draw.color[3] = opacity;
    draw.name = part.name;
    scene.meshes.push_back(draw);
  }
}

void AddObject(render::Scene& scene, const std::shared_ptr<const render::MeshGeometry>& object,
               float opacity) {
  render::MeshDraw draw;
  draw.geometry = object;
  draw.color = Eigen::Vector4f(0.86f, 0.74f, 0.56f, opacity);
  draw.name = "object";
  scene.meshes.push_back(draw);
}

void AddHeatmap(render::Scene& scene, const Points& points, const std::vector<float>& scalars,
                render::Colormap colormap, const std::string& title, float radius) {
  render::PointSetDraw set;
  set.positions.reserve(points.rows());
  for (int i = 0; i < points.rows(); ++i) set.positions.push_back(points.row(i).transpose().cast<float>());
  set.radius = radius;
  set.colormap = colormap;
  if (!scalars.empty()) {
    set.scalars = scalars;
    std::tie(set.scalar_min, set.scalar_max) = FieldRange(scalars);
    scene.colorbar = render::ColorBarDraw{title, colormap, set.scalar_min, set.scalar_max};
  }
  scene.points.push_back(std::move(set));
}

std::shared_ptr<const render::MeshGeometry> PaintedGeometry(const TriMesh& mesh, const Points& points,
                                                            const std::vector<float>& scalars, render::Colormap colormap) {
  const double spacing = std::sqrt(SurfaceArea(mesh) / std::max<Eigen::Index>(1, points.rows()));
  const TriMesh fine = Subdivided(mesh, std::max(0.5 * spacing, 1e-4));
  const std::vector<float> values = InterpolateField(points, scalars, fine.vertices, 8);  // 8: smoother than 4
  const auto [lo, hi] = FieldRange(scalars);
  const auto g = MakeGeometry(fine);
  g->colors.resize(g->positions.size());
  for (size_t v = 0; v < values.size(); ++v) {
    const Eigen::Vector3f rgb = render::MapColor(colormap, (values[v] - lo) / (hi - lo));
    for (int k = 0; k < 3; ++k) g->colors[3 * v + k] = rgb[k];
  }
  return g;
}

void AddPaintedObject(render::Scene& scene, const std::shared_ptr<const render::MeshGeometry>& painted,
                      const std::vector<float>& scalars, render::Colormap colormap, const std::string& title,
                      float opacity) {
  AddObject(scene, painted, opacity);
  const auto [lo, hi] = FieldRange(scalars);
  scene.colorbar = render::ColorBarDraw{title, colormap, lo, hi};
}

void AddKeypointMarkers(render::Scene& scene, const Eigen::Matrix<double, Eigen::Dynamic, 3>& points,
                        float radius) {
  for (int i = 0; i < points.rows(); ++i) {
    render::MarkerDraw m;
    m.position = points.row(i).transpose().cast<float>();
    m.radius = radius;
    m.color = Eigen::Vector4f(0.92f, 0.18f, 0.15f, 1);
    m.label = std::to_string(i);
    scene.markers.push_back(m);
  }
}

}  // namespace geomatch::app
