#pragma once
// Turns core objects (hands at a pose, object meshes, clouds, keypoints) into the renderer's
// plain-data scene. Geometry is converted once and shared between frames.
#include <memory>
#include <vector>

#include "core/geometry/point_cloud.h"
#include "core/geometry/tri_mesh.h"
#include "core/hand/hand_model.h"
#include "render/scene.h"

namespace geomatch::app {

std::shared_ptr<const render::MeshGeometry> ToGeometry(const TriMesh& mesh);

// The hand's visual meshes, converted once; Draw places them at the given link transforms.
class HandDrawable {
 public:
  explicit HandDrawable(const HandModel& hand);
  // Links marked in `highlighted` (one flag per link) are drawn in `highlight` instead.
  void Draw(render::Scene& scene, const std::vector<Eigen::Isometry3d>& T_world_links,
            float opacity = 1.0f, const std::vector<bool>* highlighted = nullptr,
            const Eigen::Vector4f& highlight = Eigen::Vector4f(0.85f, 0.15f, 0.12f, 1)) const;

 private:
  struct Part {
    int link;
    std::string name;  // the link's
    Eigen::Isometry3d T_link_visual;
    std::shared_ptr<const render::MeshGeometry> geometry;
  };
  std::vector<Part> parts_;
};

void AddObject(render::Scene& scene, const std::shared_ptr<const render::MeshGeometry>& object,
               float opacity = 1.0f);
// A heatmap cloud; adds a colour bar titled `title` when scalars are given.
void AddHeatmap(render::Scene& scene, const Points& points, const std::vector<float>& scalars,
                render::Colormap colormap, const std::string& title, float radius);
// A per-point field painted on the object's surface: `mesh` refined to about half the cloud's
// spacing, the field interpolated at its vertices from `points` (core/geometry/surface_field.h),
// coloured through `colormap` over the field's own range, as AddHeatmap colours dots.
std::shared_ptr<const render::MeshGeometry> PaintedGeometry(const TriMesh& mesh, const Points& points,
                                                            const std::vector<float>& scalars, render::Colormap colormap);
// The painted object and the colour bar (titled `title`, the field's range).
void AddPaintedObject(render::Scene& scene, const std::shared_ptr<const render::MeshGeometry>& painted,
                      const std::vector<float>& scalars, render::Colormap colormap, const std::string& title,
                      float opacity = 1.0f);
// Numbered keypoint markers ("0".."5").
void AddKeypointMarkers(render::Scene& scene, const Eigen::Matrix<double, Eigen::Dynamic, 3>& points,
                        float radius);

Eigen::Vector4f LinkColor(int link);

}  // namespace geomatch::app
