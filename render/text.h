#pragma once
// Bitmap text for labels and legends (stb_easy_font), as 2D triangles in pixel coordinates.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace geomatch::render {

struct OverlayVertex {
  float x, y;        // pixels, origin top-left
  float r, g, b, a;
};

// Appends the triangles of `text` with its top-left corner at (x, y), `scale` x the font's
// ~7 px glyph height.
void AppendText(std::vector<OverlayVertex>& out, const std::string& text, float x, float y,
                float scale, const Eigen::Vector4f& color);
// Width of `text` in pixels at `scale`.
float TextWidth(const std::string& text, float scale);
// Appends a filled rectangle (two triangles), per-corner colours top-left, top-right,
// bottom-right, bottom-left.
void AppendRect(std::vector<OverlayVertex>& out, float x0, float y0, float x1, float y1,
                const Eigen::Vector4f& c_tl, const Eigen::Vector4f& c_tr,
                const Eigen::Vector4f& c_br, const Eigen::Vector4f& c_bl);

}  // namespace geomatch::render
