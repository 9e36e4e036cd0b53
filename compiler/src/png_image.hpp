// An RGB image and its PNG encoding through libpng, for eodmc render.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace eodmc {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, row 0 at the top, 3 bytes a pixel

  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  uint8_t* at(int x, int y) { return rgb.data() + (static_cast<size_t>(y) * width + x) * 3; }
};

// Writes the image as a PNG, atomically (temporary file, then rename). Throws std::runtime_error.
void writePng(const std::string& path, const RgbImage& image);

}  // namespace eodmc
