// The README gallery: results/gallery/ holds snapshots of hilliness and forest made
// with `capbench render --episode` from real CAP episodes (their render records
// beside them), and of the imported real forest scene; each PNG is small and shows
// what its caption claims, counted in pixels of the snapshot colours.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"
#include "capbench/render/renderer.hpp"
#include "capbench/worlds/png_io.hpp"

namespace {

namespace fs = std::filesystem;
using capbench::testing::read_file;
using capbench::testing::source_dir;

const std::string kGallery = source_dir() + "/results/gallery/";

int count_colour(const capbench::PngImage& img, const capbench::render::Rgb& want, int tol = 6) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      bool ok = true;
      for (int c = 0; c < 3; ++c)
        ok = ok && std::abs(img.at(x, y, c) - static_cast<int>(std::lround(want[c] * 255))) <= tol;
      n += ok;
    }
  return n;
}

TEST(Gallery, ReadmeShowsEverySnapshotAndEachIsSmall) {
  const std::string readme = read_file(source_dir() + "/README.md");
  for (const char* name : {"hilliness", "forest", "real_forest"}) {
    const std::string png = kGallery + name + ".png";
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_LT(fs::file_size(png), 300u * 1024u) << png;
    EXPECT_NE(readme.find(std::string("results/gallery/") + name + ".png"), std::string::npos) << name;
    const capbench::PngImage img = capbench::read_png(png);
    EXPECT_GE(img.width, 640) << png;
  }
}

TEST(Gallery, HillinessAndForestShowCapsEpisodeWithTrajectoryAndPies) {
  const capbench::render::Style style;
  for (const char* name : {"hilliness", "forest"}) {
    const auto j = nlohmann::json::parse(read_file(kGallery + name + ".json"));
    EXPECT_EQ(j["world"], name);
    EXPECT_EQ(j["episode"]["planner"], "cap") << name;
    EXPECT_GT(j["episode"]["plan_poses"].get<int>(), 10) << name;
    EXPECT_GT(j["episode"]["executed_samples"].get<int>(), 10) << name;
    EXPECT_GE(j["pies"].get<int>(), 6) << name;
    const capbench::PngImage img = capbench::read_png(kGallery + name + ".png");
    EXPECT_GT(count_colour(img, style.planned) + count_colour(img, style.arrow), 100)
        << name << ": red trajectory and its pose arrows";
    EXPECT_GT(count_colour(img, style.executed), 100) << name << ": blue executed path";
    EXPECT_GT(count_colour(img, style.pie_ok), 150) << name << ": green pie sectors";
  }
}

TEST(Gallery, RealForestIsTheImportedUnevenPlannerScene) {
  const auto j = nlohmann::json::parse(read_file(kGallery + "real_forest.json"));
  EXPECT_NE(j["world_description"].get<std::string>().find("forest_terrain.dae"), std::string::npos);
  EXPECT_GT(j["trees"].get<int>(), 10);
}

}  // namespace
