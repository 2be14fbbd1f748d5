#include "scene/contact_sheet.h"

#include <algorithm>

#include "core/common/error.h"
#include "render/camera.h"

namespace geomatch::app {

SheetCanvas::SheetCanvas(int count, int columns, int tile_width, int tile_height)
    : tile_width_(tile_width), tile_height_(tile_height) {
  if (count < 1 || columns < 1)
    throw Error("a contact sheet needs at least one tile and one column");
  columns_ = std::min(columns, count);
  rows_ = (count + columns_ - 1) / columns_;
  canvas_.width = tile_width * columns_;
  canvas_.height = tile_height * rows_;
  canvas_.rgba.assign(static_cast<size_t>(canvas_.width) * canvas_.height * 4, 255);
}

void SheetCanvas::Place(int index, const render::Image& tile) {
  render::Blit(canvas_, tile, (index % columns_) * tile_width_, (index / columns_) * tile_height_);
}

render::Camera FramingCamera(render::Bounds3f frame, const std::string& view, float aspect) {
  const Eigen::Vector3f pad = 0.15f * (frame.max - frame.min);
  frame.min -= pad;
  frame.max += pad;
  render::OrbitCamera camera;
  camera.SetView(view);
  camera.Fit(frame, aspect);
  return camera.ToCamera();
}

}  // namespace geomatch::app
