#pragma once
// Line charts drawn on the CPU into an Image (no GL context needed): loss curves of training runs.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "render/image.h"

namespace geomatch::render {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  Eigen::Vector4f color{0.2f, 0.4f, 0.8f, 1.0f};
  std::vector<double> low, high;  // optional: an interval per point, drawn as a bar with caps
};

struct PlotAxes {
  bool log2_x = false;  // x on a log2 scale, ticked at the series' x values only (try counts 1, 4, ...)
  double y_min = std::numeric_limits<double>::quiet_NaN(), y_max = std::numeric_limits<double>::quiet_NaN();  // else the data's
};

// Tick positions at the round step (1, 2 or 5 times a power of ten) giving the interval count
// nearest `count` over [lo, hi]; `decimals` gets the digits after the point that step needs. Epochs
// 1..30 get 5, 10, ..., 30.
std::vector<double> PlotTicks(double lo, double hi, int count, int* decimals);

// Axes with ticks, a legend, a title; series with non-finite values skip those points. With
// `axes.log2_x`, x values must be positive (others are skipped).
Image LinePlot(const std::vector<PlotSeries>& series, const std::string& title, const std::string& x_label,
               int width = 800, int height = 500, const PlotAxes& axes = {});

}  // namespace geomatch::render
