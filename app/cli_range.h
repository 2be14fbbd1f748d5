#pragma once
// A range check for floating-point options that also refuses NaN: CLI::Range lets it through,
// since every comparison with NaN is false.
#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>
#include <string>

namespace geomatch::app {

inline CLI::Validator FiniteRange(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << " - " << hi << "]";
  return CLI::Validator(
      [lo, hi, r = range.str()](std::string& text) -> std::string {
        double v = 0;
        if (CLI::detail::lexical_cast(text, v) && std::isfinite(v) && v >= lo && v <= hi) return {};
        return "Value " + text + " is not a number in " + r;
      },
      "FLOAT in " + range.str());
}

}  // namespace geomatch::app
