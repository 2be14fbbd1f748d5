// The inspector's scene: the hand, the object, clouds, heatmaps, keypoints, IK targets and, while
// a recording plays, the physics overlays (grasp_overlay.h); and the compare view's scene.
#include <algorithm>
#include <cstdio>

#include "app/inspector/inspector_grasp_parts.h"
#include "app/inspector/inspector_state.h"
#include "core/hand/kinematics.h"

namespace geomatch::app {

namespace {

constexpr float kLegendTop = 34;  // pixels: the legend's first line, under the caption
constexpr float kLine = 24;       // pixels from one caption line to the next

// Where the recording is at `now`; in a split view (half as wide) the view's name goes on a line
// of its own above. Returns where the legend starts.
float AddCaption(render::Scene& scene, const std::string& view, const ShakeFrame& now, const SimOptions& options,
                 double moved) {
  char text[160];
  std::snprintf(text, sizeof text, "%s%.2f s  %s  moved %.1f mm", view.empty() ? "t = " : "", now.time,
                PhaseAt(options, now.time).c_str(), 1000 * moved);
  float y = 10;
  if (!view.empty()) {
    scene.texts.push_back({view, {12, y}});
    y += kLine;
  }
  scene.texts.push_back({text, {12, y}});
  return y + kLine;
}
constexpr float kPhysicsObjectAlpha = 0.45f;

}  // namespace

void InspectorState::FitView(float aspect) { camera.Fit(render::SceneBounds(BuildScene()), aspect); }

std::shared_ptr<const render::MeshGeometry> InspectorState::PaintedObject() const {
  if (!painted_ || painted_values_ != heatmap_->values) {
    painted_ = PaintedGeometry(*object_mesh_, heatmap_->points, heatmap_->values, render::Colormap::kViridis);
    painted_values_ = heatmap_->values;
  }
  return painted_;
}

render::Scene InspectorState::BuildScene() const {
  render::Scene scene;
  scene.camera = camera.ToCamera();
  const bool painted = paint_heatmap && heatmap_ && !heatmap_->values.empty() && object_mesh_ && show_object;
  float legend_top = kLegendTop;
  // See-through enough, while a recording plays, for the arrows and trails inside the object.
  const float object_alpha = !hand_ ? 1.0f : ShowingShake() ? kPhysicsObjectAlpha : 0.9f;
  if (object_ && show_object) {
    if (painted) {
      AddPaintedObject(scene, PaintedObject(), heatmap_->values, render::Colormap::kViridis, heatmap_->title,
                       object_alpha);
    } else {
      AddObject(scene, object_, object_alpha);
    }
    if (ShowingShake()) {
      // The object where the recording has it; the trails come with the other overlays.
      const ShakeFrame& now = FrameAt(recording_->result, shake_time);
      scene.meshes.back().model = now.object.matrix().cast<float>();
      const GraspRow* row = selected_row_ >= 0 ? &table_.rows()[selected_row_] : nullptr;
      const std::string view = !comparing() ? "" : row ? "A: #" + std::to_string(row->index) + " " + row->hand + " on " + row->object : "A";
      legend_top = AddCaption(scene, view, now, recording_->options, ShakeDisplacementNow());
    }
  }
  if (heatmap_ && show_object && !painted) {
    const Eigen::Vector3d extent = heatmap_->points.colwise().maxCoeff() - heatmap_->points.colwise().minCoeff();
    AddHeatmap(scene, heatmap_->points, heatmap_->values, render::Colormap::kViridis, heatmap_->title,
               static_cast<float>(std::max(extent.norm(), 1e-3) * 0.007));
  }
  if (!prediction_markers_.empty()) {
    const render::Bounds3f b = render::SceneBounds(scene);
    for (const auto& [vertex, label] : prediction_markers_) {
      render::MarkerDraw m;
      m.position = prediction_points_.row(vertex).transpose().cast<float>();
      m.label = label;
      m.color = Eigen::Vector4f(0.95f, 0.45f, 0.1f, 1);
      m.radius = 0.012f * (b.max - b.min).norm();
      scene.markers.push_back(m);
    }
  }
  if (!hand_) return scene;
  const auto T = Transforms();
  hand_drawable_->Draw(scene, T, show_cloud ? 0.55f : 1.0f);
  const render::Bounds3f b = render::SceneBounds(scene);
  const float size = (b.max - b.min).norm();
  if (show_cloud) {
    const PointCloud cloud = HandCloudInWorld(cloud_, T);
    render::PointSetDraw points;
    for (int i = 0; i < cloud.Size(); ++i) points.positions.push_back(cloud.points.row(i).transpose().cast<float>());
    points.radius = 0.004f * size;
    points.color = Eigen::Vector4f(0.15f, 0.3f, 0.55f, 1);
    scene.points.push_back(std::move(points));
  }
  if (show_keypoints) {
    auto marker = [&](const LinkPoint& p, const std::string& label, const Eigen::Vector4f& color, float r) {
      render::MarkerDraw m;
      m.position = (T[hand_->LinkIndex(p.link)] * p.p_link).cast<float>();
      m.label = label;
      m.color = color;
      m.radius = r * size;
      m.outline_hidden = true;  // a keypoint behind the hand still shows where it is
      scene.markers.push_back(m);
    };
    const auto& a = editor_.annotation();
    for (int i = 0; i < kNumKeypoints; ++i) {
      if (!a.slots[i]) continue;
      const bool selected = !pick_palm && i == selected_slot;
      marker(*a.slots[i], std::to_string(i), selected ? Eigen::Vector4f(1, 0.8f, 0.1f, 1) : Eigen::Vector4f(0.92f, 0.18f, 0.15f, 1),
             selected ? 1.33f * kKeypointMarkerRadius : kKeypointMarkerRadius);
    }
    if (a.palm) marker(*a.palm, "palm", Eigen::Vector4f(0.2f, 0.75f, 0.3f, 1), pick_palm ? 0.016f : 0.012f);
  }
  if (ik_targets_) {
    // Targets in blue, each joined to its keypoint by a line: the residuals, seen.
    const Eigen::VectorXd errors = IkErrors();
    render::LineSetDraw residuals;
    residuals.color = Eigen::Vector4f(0.2f, 0.45f, 1.0f, 1);
    for (int i = 0; i < kNumKeypoints; ++i) {
      render::MarkerDraw m;
      m.position = ik_targets_->row(i).transpose().cast<float>();
      m.label = "T" + std::to_string(i);
      m.color = Eigen::Vector4f(0.2f, 0.45f, 1.0f, 1);
      m.radius = 0.008f * size;
      scene.markers.push_back(m);
      if (errors.size() == kNumKeypoints && editor_.annotation().slots[i]) {
        const LinkPoint& p = *editor_.annotation().slots[i];
        residuals.points.push_back(m.position);
        residuals.points.push_back((T[hand_->LinkIndex(p.link)] * p.p_link).cast<float>());
      }
    }
    if (!residuals.points.empty()) scene.lines.push_back(std::move(residuals));
  }
  if (ShowingShake()) {
    AddPhysicsOverlays(scene, *recording_, shake_time, overlays, NewtonsPerCm(), OverlaySize(*object_mesh_, size),
                       legend_top);
  }
  return scene;
}

render::Scene InspectorState::BuildCompareScene() const {
  render::Scene scene;
  scene.camera = camera.ToCamera();
  if (!compare_) return scene;
  const CompareView& v = *compare_;
  const Recording* rec = v.recording.get();
  const bool playing = rec && shake_view && !rec->result.frames.empty();
  AddObject(scene, v.object, playing ? kPhysicsObjectAlpha : 0.9f);
  std::vector<Eigen::Isometry3d> T = LinkTransforms(*v.hand, v.q);
  const GraspRow& row = table_.rows().at(v.row);
  const std::string what = "B: #" + std::to_string(row.index) + " " + row.hand + " on " + row.object + ", " + EngineName(v.engine);
  float legend_top = kLegendTop;
  if (playing) {
    const ShakeFrame& now = FrameAt(rec->result, shake_time);
    scene.meshes.back().model = now.object.matrix().cast<float>();
    T = now.links;
    const double moved = (now.object.translation() - rec->result.frames.front().object.translation()).norm();
    legend_top = AddCaption(scene, what, now, rec->options, moved);
  } else {
    const std::string state = !v.error.empty() ? "  failed: " + v.error : v.request ? "  running..." : "";
    scene.texts.push_back({what + state, {12, 10}});
  }
  v.drawable->Draw(scene, T, 1.0f);
  const render::Bounds3f b = render::SceneBounds(scene);
  if (playing) {
    AddPhysicsOverlays(scene, *rec, shake_time, overlays, NewtonsPerCm(), OverlaySize(*v.mesh, (b.max - b.min).norm()),
                       legend_top);
  }
  return scene;
}

}  // namespace geomatch::app
