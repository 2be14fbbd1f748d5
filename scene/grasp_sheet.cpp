#include "scene/grasp_sheet.h"

#include <algorithm>
#include <cmath>

#include "scene/contact_sheet.h"
#include "render/text.h"

namespace geomatch::app {
namespace {

constexpr const char* kDirections[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
const Eigen::Vector4f kHeld(0.16f, 0.56f, 0.28f, 1), kFailed(0.78f, 0.18f, 0.15f, 1);
const Eigen::Vector4f kInk(0.1f, 0.1f, 0.12f, 1), kWhite(1, 1, 1, 1);
constexpr float kTitleScale = 1.6f, kCaptionScale = 1.8f, kBadgeScale = 1.8f;

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

render::Bounds3f BoundsOf(const render::MeshDraw& draw) {
  render::Bounds3f b;
  const std::vector<float>& p = draw.geometry->positions;
  for (size_t v = 0; v + 2 < p.size(); v += 3) {
    b.Extend((draw.model * Eigen::Vector4f(p[v], p[v + 1], p[v + 2], 1)).head<3>());
  }
  return b;
}

// The object's bounds grown by the hand's vertices near it: the fingers and palm, not a forearm
// that would make the grasp itself tiny.
render::Bounds3f GraspFrame(const render::Scene& scene, const render::Bounds3f& object) {
  const float reach = std::max(0.6f * (object.max - object.min).norm(), 0.04f);
  const Eigen::Vector3f lo = object.min.array() - reach, hi = object.max.array() + reach;
  render::Bounds3f frame = object;
  for (size_t m = 1; m < scene.meshes.size(); ++m) {  // 0 is the object
    const render::MeshDraw& draw = scene.meshes[m];
    const std::vector<float>& p = draw.geometry->positions;
    for (size_t v = 0; v + 2 < p.size(); v += 3) {
      const Eigen::Vector3f w =
          (draw.model * Eigen::Vector4f(p[v], p[v + 1], p[v + 2], 1)).head<3>();
      if ((w.array() >= lo.array()).all() && (w.array() <= hi.array()).all()) frame.Extend(w);
    }
  }
  return frame;
}

// `text` at `scale`, shrunk to fit `width` pixels.
render::TextDraw Fitted(const std::string& text, float x, float y, float width, float scale,
                        const Eigen::Vector4f& color) {
  render::TextDraw t{text, {x, y}, color, scale};
  t.scale = std::min(scale, width / std::max(1.0f, render::TextWidth(text, 1.0f)));
  return t;
}

// The overlay of one tile: title, badge, caption and measures.
void AddLabels(render::Scene& scene, const SheetGrasp& g, int w, int h) {
  float title_room = w - 16.0f;
  if (g.outcome) {
    const std::string word = g.outcome->success ? "HELD" : "FAILED";
    const float tw = render::TextWidth(word, kBadgeScale), pad = 6;
    const Eigen::Vector2f max(w - 6.0f, 6 + 7 * kBadgeScale + 2 * pad);
    scene.rects.push_back({{max.x() - tw - 2 * pad, 6}, max, g.outcome->success ? kHeld : kFailed});
    scene.texts.push_back({word, {max.x() - tw - pad, 6 + pad}, kWhite, kBadgeScale});
    title_room -= tw + 2 * pad + 8;
    const std::string measures = OutcomeMeasures(*g.outcome);
    const float line = 7 * kCaptionScale + 8;
    float y = h - line;
    if (!measures.empty()) {
      scene.texts.push_back(Fitted(measures, 8, y, w - 16.0f, kCaptionScale, kInk));
      y -= line;
    }
    scene.texts.push_back(Fitted(OutcomeCaption(*g.outcome), 8, y, w - 16.0f, kCaptionScale,
                                 g.outcome->success ? kHeld : kFailed));
  }
  scene.texts.push_back(Fitted("#" + std::to_string(g.index) + " " + g.hand_name, 8, 8, title_room,
                               kTitleScale, kInk));
  scene.texts.push_back(
      Fitted(g.object_name, 8, 10 + 7 * kTitleScale + 4, title_room, kTitleScale, kInk));
}

render::Image Tile(render::Renderer& renderer, const SheetGrasp& g, const SheetStyle& style) {
  render::Scene scene;
  scene.grid = false;
  AddObject(scene, g.object);
  const render::Bounds3f object = BoundsOf(scene.meshes.front());
  g.hand->Draw(scene, g.links, 0.9f);
  scene.camera = FramingCamera(GraspFrame(scene, object), style.view,
                               float(style.tile_width) / style.tile_height);
  AddLabels(scene, g, style.tile_width, style.tile_height);
  // A hairline between tiles.
  const Eigen::Vector4f line(0.82f, 0.82f, 0.85f, 1);
  scene.rects.push_back(
      {{0, style.tile_height - 1.0f}, {float(style.tile_width), float(style.tile_height)}, line});
  scene.rects.push_back(
      {{style.tile_width - 1.0f, 0}, {float(style.tile_width), float(style.tile_height)}, line});
  return renderer.Render(scene, style.tile_width, style.tile_height);
}

}  // namespace

std::string OutcomeCaption(const GraspOutcome& o) {
  if (o.success) return "held";
  const bool direction = o.lost_at >= 0 && o.lost_at < 6;
  const std::string where = direction ? std::string(" ") + kDirections[o.lost_at] : "";
  const double moved = direction ? o.displacement[o.lost_at] : 0;
  const std::string distance =
      direction && std::isfinite(moved) ? Format(" %.1f cm", 100 * moved) : "";
  if (o.cause == "push") return "push" + where + distance;
  if (o.cause == "trial") return "gravity" + where + distance;
  if (o.cause == "penetration") {
    const double mm = 1000 * o.initial_penetration;
    return "penetration " + Format(mm < 10 ? "%.1f mm" : "%.0f mm", mm);
  }
  if (o.cause == "blow-up") return "blow-up";
  if (o.cause == "error") return "error";
  return o.failure.empty() ? "failed" : o.failure;
}

std::string OutcomeMeasures(const GraspOutcome& o) {
  std::string out;
  if (o.epsilon) out = "eps " + Format("%.3f", *o.epsilon);
  if (o.trials_count > 0) {
    out += (out.empty() ? "" : "  ") + Format("p %.2f", double(o.trials_held) / o.trials_count) +
           " (" + std::to_string(o.trials_held) + "/" + std::to_string(o.trials_count) + ")";
  }
  return out;
}

render::Image RenderGraspSheet(render::Renderer& renderer, const std::vector<SheetGrasp>& grasps,
                               const SheetStyle& style) {
  SheetCanvas canvas(static_cast<int>(grasps.size()), style.columns, style.tile_width,
                     style.tile_height);
  for (size_t i = 0; i < grasps.size(); ++i)
    canvas.Place(static_cast<int>(i), Tile(renderer, grasps[i], style));
  return canvas.image();
}

}  // namespace geomatch::app
