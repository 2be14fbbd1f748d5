#include "render/label_layout.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace geomatch::render {
namespace {

constexpr float kGap = 2;      // pixels kept free between two labels
constexpr int kTries = 16;     // spots tried above and below before giving up
// The box's corner relative to its marker: up and to the right, clear of the marker's sphere.
constexpr float kOffsetX = 5, kOffsetY = -25;

// The area two boxes share, each grown by the gap kept between labels.
float OverlapArea(const Eigen::Vector2f& a, const Eigen::Vector2f& sa, const Eigen::Vector2f& b, const Eigen::Vector2f& sb) {
  const float w = std::min(a.x() + sa.x(), b.x() + sb.x()) + kGap - std::max(a.x(), b.x());
  const float h = std::min(a.y() + sa.y(), b.y() + sb.y()) + kGap - std::max(a.y(), b.y());
  return w > 0 && h > 0 ? w * h : 0;
}

// A thin quad from a to b (the overlay draws triangles only).
void AppendSegment(std::vector<OverlayVertex>& out, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                   const Eigen::Vector4f& c) {
  const Eigen::Vector2f d = b - a;
  if (d.norm() < 1e-3f) return;
  const Eigen::Vector2f n = Eigen::Vector2f(-d.y(), d.x()).normalized() * 0.75f;
  const Eigen::Vector2f p[4] = {a + n, b + n, b - n, a - n};
  for (int i : {0, 1, 2, 0, 2, 3}) out.push_back({p[i].x(), p[i].y(), c[0], c[1], c[2], c[3]});
}

Eigen::Vector2f RightSpot(const LabelBox& box) { return box.anchor + Eigen::Vector2f(kOffsetX, kOffsetY); }
Eigen::Vector2f LeftSpot(const LabelBox& box) {
  return box.anchor + Eigen::Vector2f(-kOffsetX - box.size.x(), kOffsetY);
}

}  // namespace

std::vector<Eigen::Vector2f> PlaceLabels(const std::vector<LabelBox>& boxes, const std::vector<LabelRect>& keep_clear,
                                         const Eigen::Vector2f& image) {
  std::vector<LabelRect> taken = keep_clear;
  for (const LabelBox& box : boxes) {
    auto inside = [&](const Eigen::Vector2f& at) {
      if (image.x() <= 0) return at;
      return Eigen::Vector2f(std::clamp(at.x(), 0.0f, std::max(0.0f, image.x() - box.size.x())),
                             std::clamp(at.y(), 0.0f, std::max(0.0f, image.y() - box.size.y())));
    };
    auto covered = [&](const Eigen::Vector2f& at) {  // pixels of other boxes this spot covers
      float area = 0;
      for (const LabelRect& r : taken) area += OverlapArea(at, box.size, r.corner, r.size);
      return area;
    };
    const Eigen::Vector2f right = RightSpot(box), left = LeftSpot(box);
    // Nearest first: beside the marker, then one step down, one up, the other side, further;
    // the first free spot, or else the one that covers least.
    Eigen::Vector2f best = inside(right);
    float least = covered(best);
    for (int k = 0; k <= kTries && least > 0; ++k) {
      const float step = (box.size.y() + kGap) * static_cast<float>((k + 1) / 2) * (k % 2 ? 1.0f : -1.0f);
      for (const Eigen::Vector2f& side : {right, left}) {
        const Eigen::Vector2f at = inside(side + Eigen::Vector2f(0, step));
        const float area = covered(at);
        if (area < least) least = area, best = at;
        if (least == 0) break;
      }
    }
    taken.push_back({best, box.size});
  }
  std::vector<Eigen::Vector2f> placed;
  for (size_t i = keep_clear.size(); i < taken.size(); ++i) placed.push_back(taken[i].corner);
  return placed;
}

void AppendMarkerLabels(std::vector<OverlayVertex>& out, const std::vector<MarkerDraw>& markers,
                        const Eigen::Matrix4f& view_proj, int width, int height, const std::vector<LabelRect>& keep_clear) {
  const Eigen::Vector4f white(1, 1, 1, 0.85f), ink(0.08f, 0.08f, 0.1f, 1), leader(0.08f, 0.08f, 0.1f, 0.7f);
  std::vector<LabelBox> boxes;
  std::vector<const std::string*> texts;
  for (const MarkerDraw& m : markers) {
    if (m.label.empty()) continue;
    const Eigen::Vector4f clip = view_proj * m.position.homogeneous();
    if (clip.w() <= 0) continue;
    const Eigen::Vector2f pixel((clip.x() / clip.w() * 0.5f + 0.5f) * width, (0.5f - clip.y() / clip.w() * 0.5f) * height);
    // The box reaches 3 px around the text (scale 2: 14 px of glyphs).
    boxes.push_back({pixel, Eigen::Vector2f(TextWidth(m.label, 2) + 6, 20)});
    texts.push_back(&m.label);
  }
  const std::vector<Eigen::Vector2f> at = PlaceLabels(boxes, keep_clear, Eigen::Vector2f(width, height));
  for (size_t i = 0; i < boxes.size(); ++i) {
    if ((at[i] - RightSpot(boxes[i])).norm() > 1 && (at[i] - LeftSpot(boxes[i])).norm() > 1) {
      // Moved off its spot: a leader from the marker to the box's nearer vertical edge.
      const float x = at[i].x() > boxes[i].anchor.x() ? at[i].x() : at[i].x() + boxes[i].size.x();
      AppendSegment(out, boxes[i].anchor, Eigen::Vector2f(x, at[i].y() + 0.5f * boxes[i].size.y()), leader);
    }
    const Eigen::Vector2f p = at[i] + Eigen::Vector2f(3, 3);  // the text's corner inside the box
    AppendRect(out, at[i].x(), at[i].y(), at[i].x() + boxes[i].size.x(), at[i].y() + boxes[i].size.y(), white, white,
               white, white);
    AppendText(out, *texts[i], p.x(), p.y(), 2, ink);
  }
}

}  // namespace geomatch::render
