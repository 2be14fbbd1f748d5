#include "render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/text.h"

namespace geomatch::render {
namespace {

void Blend(Image& im, int x, int y, const Eigen::Vector4f& c) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  uint8_t* p = im.Pixel(x, y);
  for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(p[k] * (1 - c[3]) + 255 * c[k] * c[3]);
}

// Filled triangles of the text overlay (stb_easy_font quads), rasterised by edge functions.
void FillTriangles(Image& im, const std::vector<OverlayVertex>& v) {
  for (size_t t = 0; t + 2 < v.size(); t += 3) {
    const OverlayVertex &a = v[t], &b = v[t + 1], &c = v[t + 2];
    const int x0 = static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))), x1 = static_cast<int>(std::ceil(std::max({a.x, b.x, c.x})));
    const int y0 = static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))), y1 = static_cast<int>(std::ceil(std::max({a.y, b.y, c.y})));
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-6f) continue;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f, py = y + 0.5f;
        const float w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const float w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const float w2 = 1 - w0 - w1;
        if (w0 >= 0 && w1 >= 0 && w2 >= 0) Blend(im, x, y, Eigen::Vector4f(a.r, a.g, a.b, a.a));
      }
    }
  }
}

void Text(Image& im, const std::string& text, float x, float y, float scale, const Eigen::Vector4f& color) {
  std::vector<OverlayVertex> v;
  AppendText(v, text, x, y, scale, color);
  FillTriangles(im, v);
}

// A line two pixels wide (Bresenham-like stepping).
void Line(Image& im, double x0, double y0, double x1, double y1, const Eigen::Vector4f& c, int width = 2) {
  const int steps = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    for (int dy = 0; dy < width; ++dy) {
      for (int dx = 0; dx < width; ++dx) Blend(im, x + dx, y + dy, c);
    }
  }
}

// v[i], or NaN past its end (a series without intervals has none).
double At(const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : std::numeric_limits<double>::quiet_NaN(); }

// A series' line, and its interval bars with caps, a little lighter than the line, `shift`
// pixels aside.
template <typename Px, typename Py>
void DrawSeries(Image& im, const PlotSeries& s, const Px& px, const Py& py, double shift) {
  for (size_t i = 1; i < s.x.size() && i < s.y.size(); ++i) {
    if (!std::isfinite(s.x[i - 1]) || !std::isfinite(s.x[i]) || !std::isfinite(s.y[i - 1]) || !std::isfinite(s.y[i])) continue;
    Line(im, px(s.x[i - 1]), py(s.y[i - 1]), px(s.x[i]), py(s.y[i]), s.color);
  }
  if (s.x.size() == 1 && !s.y.empty()) Line(im, px(s.x[0]) - 3, py(s.y[0]), px(s.x[0]) + 3, py(s.y[0]), s.color, 3);
  const Eigen::Vector4f bar(s.color[0], s.color[1], s.color[2], 0.6f);
  for (size_t i = 0; i < s.x.size(); ++i) {
    const double lo = At(s.low, i), hi = At(s.high, i);
    if (!std::isfinite(s.x[i]) || !std::isfinite(lo) || !std::isfinite(hi)) continue;
    const double x = px(s.x[i]) + shift;
    Line(im, x, py(lo), x, py(hi), bar, 1);
    Line(im, x - 3, py(lo), x + 3, py(lo), bar, 1);
    Line(im, x - 3, py(hi), x + 3, py(hi), bar, 1);
  }
}

std::string Number(double v, int decimals) {
  char text[32];
  if (std::abs(v) >= 1e5 || decimals > 4) {
    std::snprintf(text, sizeof text, "%.3g", v);
  } else {
    std::snprintf(text, sizeof text, "%.*f", decimals, std::abs(v) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : v);
  }
  return text;
}

}  // namespace

std::vector<double> PlotTicks(double lo, double hi, int count, int* decimals) {
  *decimals = 0;
  if (!(hi > lo) || count < 1 || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / count, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;  // the round step whose interval count is nearest `count`
  for (double m : {2.0, 5.0, 10.0}) {
    if (std::abs((hi - lo) / (m * magnitude) - count) < std::abs((hi - lo) / step - count)) step = m * magnitude;
  }
  *decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  std::vector<double> out;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) out.push_back(k * step);
  return out;
}

Image LinePlot(const std::vector<PlotSeries>& series_in, const std::string& title, const std::string& x_label,
               int width, int height, const PlotAxes& axes) {
  Image im{width, height, std::vector<uint8_t>(static_cast<size_t>(width) * height * 4, 255)};
  // The legend sits in rows between the title and the plot, where it hides no data.
  const int left = 70, right = width - 20, bottom = height - 50;
  std::vector<std::pair<float, int>> legend_at;  // per series: x and row
  {
    float x = left;
    int row = 0;
    for (const PlotSeries& s : series_in) {
      const float w = 32 + TextWidth(s.name, 1.5f) + 24;
      if (x > left && x + w > right) x = left, ++row;
      legend_at.emplace_back(x, row);
      x += w;
    }
  }
  const int top = 40 + (legend_at.empty() ? 0 : 20 * (legend_at.back().second + 1));
  // On a log2 axis the series are drawn against log2(x); non-positive x are dropped.
  std::vector<PlotSeries> series = series_in;
  if (axes.log2_x) {
    for (PlotSeries& s : series) {
      for (double& x : s.x) x = x > 0 ? std::log2(x) : std::numeric_limits<double>::quiet_NaN();
    }
  }
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const PlotSeries& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      for (double y : {s.y[i], At(s.low, i), At(s.high, i)}) {
        if (!std::isfinite(y)) continue;
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
    }
  }
  if (xmin > xmax) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (xmax - xmin < 1e-12) xmax = xmin + 1;
  if (ymax - ymin < 1e-12) ymax = ymin + 1;
  const double pad = 0.05 * (ymax - ymin);
  ymin = std::isfinite(axes.y_min) ? axes.y_min : ymin - pad;
  ymax = std::isfinite(axes.y_max) ? axes.y_max : ymax + pad;
  if (axes.log2_x) {  // half a step of room either side, so the end points and their bars show
    xmin -= 0.25;
    xmax += 0.25;
  }
  auto px = [&](double x) { return left + (x - xmin) / (xmax - xmin) * (right - left); };
  auto py = [&](double y) { return bottom - (y - ymin) / (ymax - ymin) * (bottom - top); };
  const Eigen::Vector4f axis(0.2f, 0.2f, 0.2f, 1), grid(0.85f, 0.85f, 0.85f, 1);
  int y_decimals = 0, x_decimals = 0;
  for (double y : PlotTicks(ymin, ymax, 5, &y_decimals)) {
    Line(im, left, py(y), right, py(y), grid, 1);
    const std::string label = Number(y, y_decimals);
    Text(im, label, left - 8 - TextWidth(label, 1.5f), static_cast<float>(py(y) - 6), 1.5f, axis);
  }
  std::vector<double> x_ticks;
  if (axes.log2_x) {  // ticked at the x values measured, not at every power of two between
    for (const PlotSeries& s : series) {
      for (double x : s.x) {
        if (std::isfinite(x) && std::find(x_ticks.begin(), x_ticks.end(), x) == x_ticks.end()) x_ticks.push_back(x);
      }
    }
    std::sort(x_ticks.begin(), x_ticks.end());
  } else {
    x_ticks = PlotTicks(xmin, xmax, 6, &x_decimals);
  }
  for (double x : x_ticks) {
    Line(im, px(x), top, px(x), bottom, grid, 1);
    const std::string label = axes.log2_x ? Number(std::exp2(x), 0) : Number(x, x_decimals);
    // Centred under the tick, kept inside the image.
    const float w = TextWidth(label, 1.5f);
    const float at = std::clamp(static_cast<float>(px(x)) - w / 2, 2.0f, width - 2 - w);
    Text(im, label, at, static_cast<float>(bottom + 8), 1.5f, axis);
  }
  Line(im, left, bottom, right, bottom, axis);
  Line(im, left, top, left, bottom, axis);
  Text(im, title, left, 10, 2.0f, axis);
  Text(im, x_label, (left + right) / 2.0f - TextWidth(x_label, 1.5f) / 2, static_cast<float>(height - 22), 1.5f, axis);
  for (size_t i = 0; i < series.size(); ++i) {
    // Each series' interval bars a few pixels aside, so that bars at one x do not hide each other.
    DrawSeries(im, series[i], px, py, 6.0 * (static_cast<double>(i) - (series.size() - 1) / 2.0));
  }
  for (size_t i = 0; i < series.size(); ++i) {
    const auto [x, row] = legend_at[i];
    const float y = 36.0f + 20.0f * row;
    Line(im, x, y + 6, x + 25, y + 6, series[i].color, 3);
    Text(im, series[i].name, x + 32, y, 1.5f, axis);
  }
  return im;
}

}  // namespace geomatch::render
