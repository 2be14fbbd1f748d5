#pragma once
// RGBA8 images: PNG files and tolerance comparison (golden-image tests).
#include <cstdint>
#include <filesystem>
#include <vector>

namespace geomatch::render {

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // row-major, top row first
  uint8_t* Pixel(int x, int y) { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
  const uint8_t* Pixel(int x, int y) const { return &rgba[4 * (static_cast<size_t>(y) * width + x)]; }
};

// Writes atomically (temporary file + rename); throws geomatch::Error naming the file.
void WritePng(const std::filesystem::path& path, const Image& image);
Image ReadPng(const std::filesystem::path& path);

// Fraction of channel values that differ by at most `tolerance` (1 for identical images; 0 if
// the sizes differ).
double FractionWithin(const Image& a, const Image& b, int tolerance);
// Number of distinct colours, a quick "is it blank or uniform?" check.
int DistinctColors(const Image& image);
// Copies `tile` into `canvas` with its top-left corner at (x, y).
void Blit(Image& canvas, const Image& tile, int x, int y);

}  // namespace geomatch::render
