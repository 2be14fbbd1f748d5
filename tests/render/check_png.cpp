// check_png FILE WIDTH HEIGHT: exits 0 if FILE is a WIDTHxHEIGHT PNG with real content (many
// colours, neither blank nor uniform), for GUI screenshot tests.
#include <cstdio>
#include <cstdlib>

#include "core/common/error.h"
#include "render/image.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_png FILE WIDTH HEIGHT\n");
    return 2;
  }
  try {
    const geomatch::render::Image image = geomatch::render::ReadPng(argv[1]);
    const int colors = geomatch::render::DistinctColors(image);
    std::printf("%s: %dx%d, %d colours\n", argv[1], image.width, image.height, colors);
    if (image.width != std::atoi(argv[2]) || image.height != std::atoi(argv[3])) return 1;
    return colors > 500 ? 0 : 1;
  } catch (const geomatch::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
