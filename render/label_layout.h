#pragma once
// Marker labels that do not cover each other: each label goes beside its marker, and one that
// would overlap a label placed before it is nudged to the nearest free spot above or below (or
// to the marker's other side), with a leader line back to its marker.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "render/scene.h"
#include "render/text.h"

namespace geomatch::render {

struct LabelBox {
  Eigen::Vector2f anchor;  // the marker's pixel
  Eigen::Vector2f size;    // the label's box, pixels
};

struct LabelRect {
  Eigen::Vector2f corner;  // top-left, pixels
  Eigen::Vector2f size;
};

// The top-left corner of every box, in order: the first ones keep the spot beside their anchor.
// No box goes over `keep_clear` (a legend, a colour bar) where a free spot is near; with an
// `image` size, boxes stay inside it.
std::vector<Eigen::Vector2f> PlaceLabels(const std::vector<LabelBox>& boxes,
                                         const std::vector<LabelRect>& keep_clear = {},
                                         const Eigen::Vector2f& image = Eigen::Vector2f::Zero());

// The labelled markers' boxes and text (projected with view_proj into a width x height image),
// placed by PlaceLabels around `keep_clear`.
void AppendMarkerLabels(std::vector<OverlayVertex>& out, const std::vector<MarkerDraw>& markers,
                        const Eigen::Matrix4f& view_proj, int width, int height,
                        const std::vector<LabelRect>& keep_clear);

}  // namespace geomatch::render
