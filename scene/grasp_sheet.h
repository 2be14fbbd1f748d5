#pragma once
// The picture of many grasps (geomatch render --sheet): a thumbnail each, the hand at the grasp
// on its object from one fixed view, framed on the object and the part of the hand near it, with
// the grasp's index, hand and object, and, when a report is given, a held / failed badge, the
// failure cause in a few words ("push -y 3.1 cm") and epsilon or the success probability.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene_builder.h"
#include "core/formats/report_file.h"
#include "render/renderer.h"

namespace geomatch::app {

struct SheetGrasp {
  int index = 0;  // in the grasps file
  std::string hand_name, object_name;
  const HandDrawable* hand = nullptr;
  std::vector<Eigen::Isometry3d> links;  // T_world_link at the grasp
  std::shared_ptr<const render::MeshGeometry> object;
  std::optional<GraspOutcome> outcome;  // none: a thumbnail without a verdict
};

struct SheetStyle {
  int tile_width = 360, tile_height = 300, columns = 4;
  std::string view = "iso";
};

render::Image RenderGraspSheet(render::Renderer& renderer, const std::vector<SheetGrasp>& grasps,
                               const SheetStyle& style = {});

// "held", "push -y 3.1 cm", "penetration 12 mm", "gravity +z 4.0 cm", "blow-up", "error".
std::string OutcomeCaption(const GraspOutcome& outcome);
// "eps 0.031  p 0.70 (7/10)", either part when the report has it; "" when it has neither.
std::string OutcomeMeasures(const GraspOutcome& outcome);

}  // namespace geomatch::app
