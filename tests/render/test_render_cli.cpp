// `capbench render` end to end: real worlds, real EGL, pixels read back from the PNG.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"
#include "capbench/worlds/png_io.hpp"

namespace {

using capbench::testing::count_lines;
using capbench::testing::run_cli;
using capbench::testing::source_dir;
using capbench::testing::TempDir;

const std::string kHilliness = source_dir() + "/worlds/hilliness.yaml";

// A trajectory as `capbench plan` writes it: t,x,y,z,yaw,roll,pitch,H,margin.
std::string straight_trajectory() {
  std::string csv = "t,x,y,z,yaw,roll,pitch,H,margin\n";
  for (int k = 0; k <= 20; ++k)
    csv += std::to_string(0.5 * k) + "," + std::to_string(4.0 + 0.5 * k) + ",20,0,0,0,0,1,0.3\n";
  return csv;
}

TEST(RenderCli, TopViewOfHillinessShowsTheTrajectoryAndPies) {
  TempDir tmp;
  const std::string traj = tmp.write("traj.csv", straight_trajectory());
  const std::string out = tmp.file("top.png");
  const auto r = run_cli("render " + kHilliness + " --camera top --size 400x400 --trajectory " + traj +
                         " --pies 3 --samples 1 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["pies"], 3);
  EXPECT_GT(j["triangles"].get<int>(), 10000);
  const capbench::PngImage img = capbench::read_png(out);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 400);
  ASSERT_EQ(img.channels, 3);
  // The square 40 x 40 m world fills 1.04 x its size: 1 m = 400 / 41.6 px, origin at
  // 0.8 m in from the edges. The trajectory runs along y = 20 (the image's middle row)
  // from x = 4 to 14; x = 9.3 lies between a pie (at 4, 9, 14) and its neighbour.
  // The path ribbon (0.12 m) and its arrows are about one pixel wide here: look for a
  // red one (path or arrow red) within 3 rows.
  const double px_per_m = 400.0 / 41.6;
  const int y = static_cast<int>(400 - (20.0 + 0.8) * px_per_m);
  auto red_near = [&](double wx) {
    const int x = static_cast<int>((wx + 0.8) * px_per_m);
    for (int dy = -3; dy <= 3; ++dy)
      if (img.at(x, y + dy, 0) > 140 && img.at(x, y + dy, 1) < 0.3 * img.at(x, y + dy, 0) &&
          img.at(x, y + dy, 2) < 0.3 * img.at(x, y + dy, 0))
        return true;
    return false;
  };
  EXPECT_TRUE(red_near(9.3));
  EXPECT_TRUE(red_near(12.2));
  EXPECT_FALSE(red_near(36.0));  // beyond the trajectory's end (and the hill's red flanks)
}

TEST(RenderCli, WithoutEglExitsTwoWithOneLineAndNoFile) {
  TempDir tmp;
  const std::string out = tmp.file("none.png");
  // GLVND finds no EGL vendor library at all: neither platform is offered.
  ::setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json", 1);
  const auto r = run_cli("render " + kHilliness + " --size 64x64 --out " + out);
  ::unsetenv("__EGL_VENDOR_LIBRARY_FILENAMES");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no usable EGL display"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("surfaceless"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("device"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RenderCli, BadOptionsExitTwoWithOneLine) {
  TempDir tmp;
  const std::string out = tmp.file("x.png");
  for (const std::string& args : {std::string("--size 12by9"), std::string("--camera sideways"),
                                  std::string("--pies 3"), std::string("--robot 1,2"),
                                  std::string("--trajectory ") + tmp.write("bad.csv", "t,a,b\n0,1,2\n")}) {
    const auto r = run_cli("render " + kHilliness + " " + args + " --out " + out);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

TEST(RenderCli, DevicePlatformRendersTheSameImage) {
  // Mesa offers EGL_EXT_device_enumeration with a software device, so the path that
  // NVIDIA machines take is exercised here too (on llvmpipe, not on a GPU).
  TempDir tmp;
  const std::string a = tmp.file("a.png"), b = tmp.file("b.png");
  const std::string common = "render " + kHilliness + " --camera chase --size 160x120 --robot 12,20,0.5 ";
  const auto ra = run_cli(common + "--egl surfaceless --out " + a);
  const auto rb = run_cli(common + "--egl device --out " + b);
  ASSERT_EQ(ra.code, 0) << ra.err;
  ASSERT_EQ(rb.code, 0) << rb.err;
  EXPECT_EQ(nlohmann::json::parse(ra.out)["egl_platform"], "surfaceless");
  EXPECT_NE(nlohmann::json::parse(rb.out)["egl_platform"].get<std::string>().find("device"), std::string::npos);
  EXPECT_EQ(capbench::read_png(a).samples, capbench::read_png(b).samples);
}

}  // namespace
