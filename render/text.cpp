#include "render/text.h"

#include <stb/stb_easy_font.h>

#include <vector>

namespace geomatch::render {

void AppendRect(std::vector<OverlayVertex>& out, float x0, float y0, float x1, float y1,
                const Eigen::Vector4f& c_tl, const Eigen::Vector4f& c_tr,
                const Eigen::Vector4f& c_br, const Eigen::Vector4f& c_bl) {
  auto v = [](float x, float y, const Eigen::Vector4f& c) {
    return OverlayVertex{x, y, c[0], c[1], c[2], c[3]};
  };
  out.push_back(v(x0, y0, c_tl));
  out.push_back(v(x1, y0, c_tr));
  out.push_back(v(x1, y1, c_br));
  out.push_back(v(x0, y0, c_tl));
  out.push_back(v(x1, y1, c_br));
  out.push_back(v(x0, y1, c_bl));
}

void AppendText(std::vector<OverlayVertex>& out, const std::string& text, float x, float y,
                float scale, const Eigen::Vector4f& color) {
  // stb_easy_font emits quads of 4 vertices, 16 bytes each (x, y, z floats + rgba bytes), up
  // to 10 quads per glyph ('8' takes 9); a short buffer silently drops the last glyphs.
  std::vector<char> buffer(text.size() * 64 * 12 + 64);
  const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr,
                                        buffer.data(), static_cast<int>(buffer.size()));
  const float* v = reinterpret_cast<const float*>(buffer.data());
  for (int q = 0; q < quads; ++q) {
    const float* c = v + q * 16;  // 4 vertices x 4 floats
    const float x0 = x + c[0] * scale, y0 = y + c[1] * scale;
    const float x1 = x + c[8] * scale, y1 = y + c[9] * scale;
    AppendRect(out, x0, y0, x1, y1, color, color, color, color);
  }
}

float TextWidth(const std::string& text, float scale) {
  return stb_easy_font_width(const_cast<char*>(text.c_str())) * scale;
}

}  // namespace geomatch::render
