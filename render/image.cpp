#include "render/image.h"

#include <stb/stb_image.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

#include "core/common/atomic_file.h"
#include "core/common/error.h"

namespace geomatch::render {

namespace {

void AppendBigEndian(std::string& out, uint32_t v) {
  const char bytes[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  out.append(bytes, 4);
}

void AppendChunk(std::string& out, const char type[4], const std::string& data) {
  AppendBigEndian(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.append(type, 4);
  out += data;
  AppendBigEndian(out, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(out.data() + start),
                                                   static_cast<uInt>(out.size() - start))));
}

}  // namespace

// PNG through zlib: one fixed row filter ("up", good for renders with flat backgrounds) and a
// fast compression level; stb's encoder tries five filters per row and takes ~3x as long.
void WritePng(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) ThrowFileError(path, "cannot write an empty image");
  const size_t row = static_cast<size_t>(image.width) * 4;
  std::string filtered(static_cast<size_t>(image.height) * (row + 1), '\0');
  for (int y = 0; y < image.height; ++y) {
    char* dst = &filtered[y * (row + 1)];
    dst[0] = 2;  // filter type "up"
    const uint8_t* cur = image.Pixel(0, y);
    const uint8_t* prev = y > 0 ? image.Pixel(0, y - 1) : nullptr;
    for (size_t i = 0; i < row; ++i) dst[1 + i] = static_cast<char>(cur[i] - (prev ? prev[i] : 0));
  }
  uLongf packed_size = compressBound(static_cast<uLong>(filtered.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(filtered.data()), static_cast<uLong>(filtered.size()), 3) != Z_OK) {
    ThrowFileError(path, "PNG compression failed");
  }
  packed.resize(packed_size);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  AppendBigEndian(header, static_cast<uint32_t>(image.width));
  AppendBigEndian(header, static_cast<uint32_t>(image.height));
  header += std::string("\x08\x06\x00\x00\x00", 5);  // 8-bit RGBA, deflate, no interlace
  AppendChunk(png, "IHDR", header);
  AppendChunk(png, "IDAT", packed);
  AppendChunk(png, "IEND", "");
  WriteTextAtomically(path, png);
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
