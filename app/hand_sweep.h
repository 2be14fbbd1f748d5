#pragma once
// hand-info --sweep: a hand at five poses from its lower to its upper joint limits, side by
// side in one picture (a row seen across the closing motion, front or side, and an iso row; one
// camera per row for all poses), so a torn linkage or a joint that closes the wrong way shows at
// a glance. Each panel can mark links in red and carry lines of red text (the collision overlay:
// checked pairs that overlap, linkages torn open), set in a band above the pictures.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "core/hand/hand_model.h"
#include "render/image.h"

namespace geomatch::app {

struct SweepPanel {
  Eigen::VectorXd joints;           // NumDof
  std::string title;                // e.g. "lower + 25%"
  std::vector<std::string> notes;   // grey lines under the title (the aperture)
  std::vector<std::string> alerts;  // red lines (overlaps, torn linkages), about 40 characters
  std::vector<bool> red_links;      // per link, empty for none
};

inline constexpr int kSweepPoses = 5;

// The picture: one column per panel, a band of text, then a row from -y ("front") or +x ("side",
// when the links move most along y) and an iso row, each tile w x h pixels.
render::Image DrawSweep(const HandModel& hand, const std::vector<SweepPanel>& panels, int w = 300,
                        int h = 260);

}  // namespace geomatch::app
