#include "render/image.h"

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace geomatch::render {

void WritePng(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) ThrowFileError(path, "cannot write an empty image");
  std::string encoded;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size);
  };
  if (!stbi_write_png_to_func(append, &encoded, image.width, image.height, 4, image.rgba.data(),
                              image.width * 4)) {
    ThrowFileError(path, "PNG encoding failed");
  }
  WriteTextAtomically(path, encoded);
}

Image ReadPng(const std::filesystem::path& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!data) {
    ThrowFileError(path, std::filesystem::exists(path) ? std::string("cannot read image: ") + stbi_failure_reason()
                                                       : std::string("image not found"));
  }
  Image image;
  image.width = w;
  image.height = h;
  image.rgba.assign(data, data + static_cast<size_t>(w) * h * 4);
  stbi_image_free(data);
  return image;
}

double FractionWithin(const Image& a, const Image& b, int tolerance) {
  if (a.width != b.width || a.height != b.height || a.rgba.empty()) return 0;
  size_t ok = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) ok += std::abs(int(a.rgba[i]) - int(b.rgba[i])) <= tolerance;
  return double(ok) / double(a.rgba.size());
}

int DistinctColors(const Image& image) {
  std::set<uint32_t> colors;
  for (size_t i = 0; i + 3 < image.rgba.size(); i += 4) {
    uint32_t c;
    std::memcpy(&c, &image.rgba[i], 4);
    colors.insert(c);
    if (colors.size() > 100000) break;
  }
  return static_cast<int>(colors.size());
}

void Blit(Image& canvas, const Image& tile, int x, int y) {
  for (int row = 0; row < tile.height && y + row < canvas.height; ++row) {
    if (y + row < 0) continue;
    const int cols = std::min(tile.width, canvas.width - x);
    if (cols <= 0 || x < 0) continue;
    std::memcpy(canvas.Pixel(x, y + row), tile.Pixel(0, row), 4 * static_cast<size_t>(cols));
  }
}

}  // namespace geomatch::render
