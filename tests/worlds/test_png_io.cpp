#include <gtest/gtest.h>

#include "../support/temp_dir.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/png_io.hpp"

using namespace capbench;

TEST(PngIo, Gray16RoundTripAndRgb) {
  capbench::testing::TempDir d;
  std::vector<std::uint16_t> g = {0, 1, 65535, 300, 40000, 7};
  write_png_gray16(d.file("g.png"), 3, 2, g.data());
  const PngImage a = read_png(d.file("g.png"));
  EXPECT_EQ(a.width, 3);
  EXPECT_EQ(a.height, 2);
  EXPECT_EQ(a.bit_depth, 16);
  EXPECT_EQ(a.samples, g);
  std::vector<std::uint8_t> rgb = {255, 0, 0, 0, 255, 0};
  write_png_rgb(d.file("c.png"), 2, 1, 3, rgb.data());
  const PngImage b = read_png(d.file("c.png"));
  EXPECT_EQ(b.channels, 3);
  EXPECT_EQ(b.at(1, 0, 1), 255);
}

TEST(PngIo, TruncatedAndMissingFilesAreInputErrors) {
  capbench::testing::TempDir d;
  std::vector<std::uint16_t> g(64 * 64, 1234);
  for (std::size_t k = 0; k < g.size(); ++k) g[k] = static_cast<std::uint16_t>(k * 977);
  write_png_gray16(d.file("g.png"), 64, 64, g.data());
  const std::string full = capbench::testing::read_file(d.file("g.png"));
  d.write("t.png", full.substr(0, full.size() / 2));
  EXPECT_THROW(read_png(d.file("t.png")), InputError);
  d.write("n.png", "not a png at all");
  EXPECT_THROW(read_png(d.file("n.png")), InputError);
  EXPECT_THROW(read_png(d.file("missing.png")), InputError);
}
