#include "app/hand_sweep.h"

#include <algorithm>

#include "scene/scene_builder.h"
#include "core/hand/kinematics.h"
#include "render/camera.h"
#include "render/gl_context.h"
#include "render/renderer.h"

namespace geomatch::app {
namespace {

// The view across the closing motion: from -y ("front") when the links move most along x
// (grippers whose jaws close along x), from +x ("side") when they move most along y.
std::string SideOn(const HandModel& hand, const std::vector<SweepPanel>& panels) {
  const auto T0 =
      LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), panels.front().joints));
  const auto T1 =
      LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), panels.back().joints));
  Eigen::Vector3d moved = Eigen::Vector3d::Zero();
  for (size_t l = 0; l < T0.size(); ++l)
    moved += (T1[l].translation() - T0[l].translation()).cwiseAbs();
  return moved.y() > moved.x() ? "side" : "front";
}

}  // namespace

render::Image DrawSweep(const HandModel& hand, const std::vector<SweepPanel>& panels, int w,
                        int h) {
  const HandDrawable drawable(hand);
  const Eigen::Vector4f kRed(0.85f, 0.15f, 0.12f, 1);
  std::vector<render::Scene> scenes;
  render::Bounds3f all;  // one camera for every pose, so the motion is what changes
  for (const SweepPanel& p : panels) {
    render::Scene scene;
    scene.grid = false;  // a grid sized to each pose would differ between the panels
    const auto T = LinkTransforms(hand, MakePose(hand, Eigen::Isometry3d::Identity(), p.joints));
    drawable.Draw(scene, T, 1.0f, p.red_links.empty() ? nullptr : &p.red_links, kRed);
    const render::Bounds3f b = render::SceneBounds(scene);
    all.Extend(b.min);
    all.Extend(b.max);
    scenes.push_back(std::move(scene));
  }
  const std::vector<std::string> views = {SideOn(hand, panels), "iso"};
  // The titles, apertures and alerts in a band above the pictures, so that no text covers a link.
  size_t lines = 0;
  for (const SweepPanel& p : panels) lines = std::max(lines, p.notes.size() + p.alerts.size());
  const int header = 32 + 14 * static_cast<int>(lines);
  const int n = static_cast<int>(panels.size());
  auto context = render::CreateContext("osmesa", {w, std::max(h, header)});
  render::Renderer renderer(*context);
  render::Image canvas{w * n, header + h * static_cast<int>(views.size()), {}};
  canvas.rgba.assign(static_cast<size_t>(canvas.width) * canvas.height * 4, 255);
  for (int i = 0; i < n; ++i) {
    render::Scene band;
    band.grid = false;
    float y = 8;
    band.texts.push_back({panels[i].title, {8, y}});
    y += 4;
    for (const std::string& note : panels[i].notes)
      band.texts.push_back({note, {8, y += 14}, {0.35f, 0.35f, 0.38f, 1}, 1.25f});
    for (const std::string& alert : panels[i].alerts)
      band.texts.push_back({alert, {8, y += 14}, kRed, 1.25f});
    render::Blit(canvas, renderer.Render(band, w, header), i * w, 0);
  }
  for (size_t v = 0; v < views.size(); ++v) {
    render::OrbitCamera camera;
    camera.SetView(views[v]);
    camera.Fit(all, float(w) / float(h));
    for (int i = 0; i < n; ++i) {
      render::Scene scene = scenes[i];
      scene.camera = camera.ToCamera();
      if (i == 0) scene.texts.push_back({hand.name() + " (" + views[v] + ")", {8.0f, h - 20.0f}});
      render::Blit(canvas, renderer.Render(scene, w, h), i * w,
                   header + static_cast<int>(v) * h);
    }
  }
  return canvas;
}

}  // namespace geomatch::app
