#pragma once
// What every contact sheet shares (dataset sheet, render --sheet): equal tiles in rows on a white
// canvas, and a camera framed on the part of a scene that matters, padded.
#include <string>

#include "render/image.h"
#include "render/scene.h"

namespace geomatch::app {

// `count` tiles of tile_width x tile_height, `columns` to a row (fewer when there are fewer
// tiles), filled row by row.
class SheetCanvas {
 public:
  SheetCanvas(int count, int columns, int tile_width, int tile_height);
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  // Copies `tile` into slot `index` (0 top-left, then along the row).
  void Place(int index, const render::Image& tile);
  const render::Image& image() const { return canvas_; }

 private:
  int columns_ = 1, rows_ = 1, tile_width_ = 0, tile_height_ = 0;
  render::Image canvas_;
};

// A camera from the named view (render::OrbitCamera::SetView) fitted to `frame` grown by 15% on
// every side, for a picture of aspect width / height.
render::Camera FramingCamera(render::Bounds3f frame, const std::string& view, float aspect);

}  // namespace geomatch::app
