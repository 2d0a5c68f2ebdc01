#pragma once
// PNG reading and writing through libpng. Writers are atomic (temporary file, then
// rename), so a failed write never leaves a partial image.
#include <cstdint>
#include <string>
#include <vector>

namespace capbench {

struct PngImage {
  int width = 0, height = 0;
  int channels = 0;   // 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA
  int bit_depth = 0;  // 8 or 16
  // Row-major samples from the top row down, channels interleaved, 16-bit samples
  // widened to uint16 (8-bit ones stored as 0..255).
  std::vector<std::uint16_t> samples;
  std::uint16_t at(int x, int y, int c = 0) const {
    return samples[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
};

// Throws InputError(path, "png", ...) for a missing, truncated or corrupt file.
PngImage read_png(const std::string& path);

// 8-bit RGB or RGBA (channels 3 or 4), rows from the top down.
void write_png_rgb(const std::string& path, int width, int height, int channels, const std::uint8_t* data);
// 16-bit greyscale, rows from the top down.
void write_png_gray16(const std::string& path, int width, int height, const std::uint16_t* data);

}  // namespace capbench
