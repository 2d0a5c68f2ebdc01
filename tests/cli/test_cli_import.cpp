#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"
#include "capbench/worlds/importers.hpp"
#include "capbench/worlds/png_io.hpp"
#include "capbench/worlds/world.hpp"

using namespace capbench::testing;
namespace fs = std::filesystem;

namespace {

std::string data_dir() { return source_dir() + "/tests/data"; }
std::string bad(const std::string& name) { return data_dir() + "/bad/" + name; }
std::string forest_dir() { return shared_data_dir() + "/uneven-planner-forest"; }
bool have_forest() { return fs::exists(forest_dir() + "/forest_terrain.dae"); }

std::size_t files_in(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

// Exit code 2, exactly one stderr line naming `names`, nothing on stdout, nothing written.
void expect_rejected(const std::string& args, const std::string& names, const TempDir& out) {
  SCOPED_TRACE(args);
  const CliResult r = run_cli(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(files_in(out.path()), 0u) << "partial output left behind";
}

}  // namespace

TEST(CliImport, EsriGridBecomesALoadableWorld) {
  TempDir d;
  const CliResult r = run_cli("world import " + data_dir() + "/small.asc -o " + d.file("w.yaml") + " --name tiny");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["name"], "tiny");
  EXPECT_EQ(j["format"], "esri");
  EXPECT_EQ(j["holes_filled"].get<int>(), 1);
  EXPECT_EQ(j["source_points"].get<int>(), 30);
  EXPECT_NEAR(j["size_m"][0].get<double>(), 5.0, 1e-12);
  EXPECT_NEAR(j["size_m"][1].get<double>(), 4.0, 1e-12);
  ASSERT_EQ(j["tasks"].size(), 1u);
  EXPECT_EQ(j["tasks"][0]["name"], "default");
  EXPECT_GT(j["tasks"][0]["straight_line_m"].get<double>(), 3.0);  // far apart on a 5 x 4 m grid
  ASSERT_TRUE(fs::exists(d.file("w.asc")));
  EXPECT_EQ(files_in(d.path()), 2u);
  const capbench::World w = capbench::load_world(d.file("w.yaml"));
  EXPECT_EQ(w.tasks.size(), 1u);
  EXPECT_NEAR(w.ground.height(4.5, 2.5), 0.4, 1e-12);  // ramp 0.1 per metre, cell centres at +0.5
  EXPECT_TRUE(fs::exists(w.robot_file)) << w.robot_file;
  // The YAML keeps where the terrain came from.
  const std::string yaml = read_file(d.file("w.yaml"));
  EXPECT_NE(yaml.find("source:"), std::string::npos);
  EXPECT_NE(yaml.find("small.asc"), std::string::npos);
}

TEST(CliImport, ImportIsDeterministic) {
  TempDir d;
  ASSERT_EQ(run_cli("world import " + data_dir() + "/small.asc -o " + d.file("a.yaml") + " --resolution 0.25").code, 0);
  ASSERT_EQ(run_cli("world import " + data_dir() + "/small.asc -o " + d.file("b.yaml") + " --resolution 0.25").code, 0);
  EXPECT_EQ(read_file(d.file("a.asc")), read_file(d.file("b.asc")));
}

TEST(CliExport, ElevationAndSlopeImages) {
  TempDir d;
  const CliResult r = run_cli("world export " + source_dir() + "/worlds/hilliness.yaml --png " + d.file("h.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["slope_png"], d.file("h.slope.png"));
  const capbench::World w = capbench::load_world(source_dir() + "/worlds/hilliness.yaml");
  EXPECT_DOUBLE_EQ(j["z_min"].get<double>(), w.ground.z_min());
  EXPECT_DOUBLE_EQ(j["z_max"].get<double>(), w.ground.z_max());
  const capbench::PngImage e = capbench::read_png(d.file("h.png"));
  EXPECT_EQ(e.bit_depth, 16);
  EXPECT_EQ(e.channels, 1);
  EXPECT_EQ(e.width, w.ground.nx());
  EXPECT_EQ(e.height, w.ground.ny());
  // Row 0 is the +y edge; the grey maps z_min..z_max to 0..65535.
  const auto& g = w.ground;
  for (int jj : {0, g.ny() / 3, g.ny() - 1})
    for (int i : {0, g.nx() / 2, g.nx() - 1}) {
      const double z = g.z_min() + (g.z_max() - g.z_min()) * e.at(i, g.ny() - 1 - jj) / 65535.0;
      EXPECT_NEAR(z, g.at(i, jj), (g.z_max() - g.z_min()) / 65535.0);
    }
  const capbench::PngImage s = capbench::read_png(d.file("h.slope.png"));
  EXPECT_EQ(s.channels, 3);
  EXPECT_EQ(s.width, e.width);
  // Hilliness has faces steeper than 40 degrees: some red pixels.
  EXPECT_GT(j["slope_fraction"]["red"].get<double>(), 0.0);
  EXPECT_GT(j["slope_fraction"]["green"].get<double>(), 0.5);
}

TEST(CliImport, BadInputCorpus) {
  TempDir d;
  const std::string o = " -o " + d.file("w.yaml");
  const std::string png = " --size 10,10 --z-range 0,1";
  expect_rejected("world import " + bad("does_not_exist.png") + o + png, "does_not_exist.png", d);
  expect_rejected("world import " + bad("truncated.png") + o + png, "truncated.png", d);
  expect_rejected("world import " + bad("not_a_png.png") + o + png, "not_a_png.png", d);
  expect_rejected("world import " + bad("truncated.png") + o, "size", d);  // PNG without --size
  expect_rejected("world import " + bad("corrupt_header.pcd") + o, "header.WIDTH", d);
  expect_rejected("world import " + bad("truncated_binary.pcd") + o, "truncated_binary.pcd", d);
  expect_rejected("world import " + bad("compressed.pcd") + o, "binary_compressed", d);
  expect_rejected("world import " + bad("no_z_field.pcd") + o, "header.FIELDS", d);
  expect_rejected("world import " + bad("empty.obj") + o, "empty.obj", d);
  expect_rejected("world import " + bad("no_triangles.obj") + o, "no_triangles.obj", d);
  expect_rejected("world import " + bad("truncated.dae") + o, "truncated.dae", d);
  expect_rejected("world import " + bad("wrong_ncols.asc") + o, "ncols", d);
  expect_rejected("world import " + bad("nan_height.asc") + o, "nan_height.asc", d);
  expect_rejected("world import " + bad("negative_cellsize.asc") + o, "cellsize", d);
  expect_rejected("world import " + data_dir() + "/small.asc" + o + " --resolution -0.5", "--resolution", d);
  expect_rejected("world import " + data_dir() + "/small.asc" + o + " --sdf " + bad("broken_pose.world"),
                  "broken_pose.world:4", d);
  expect_rejected("world import " + data_dir() + "/small.asc" + o + " --sdf " + bad("unclosed_model.world"),
                  "unclosed_model.world", d);
  expect_rejected("world import " + data_dir() + "/small.asc" + o + " --sdf " + bad("missing.world"),
                  "missing.world", d);
  // World files: info and export name the YAML, with its line.
  const std::string p = " --png " + d.file("x.png");
  expect_rejected("world export " + bad("unknown_key.yaml") + p, "unknown_key.yaml:4", d);
  expect_rejected("world export " + bad("wrong_type.yaml") + p, "wrong_type.yaml:5", d);
  expect_rejected("world export " + bad("negative_resolution.yaml") + p, "negative_resolution.yaml:4", d);
  expect_rejected("world export " + bad("nan_terrain.yaml") + p, "nan_height.asc", d);
  expect_rejected("world export " + bad("png_without_size.yaml") + p, "size", d);
  expect_rejected("world info " + bad("unknown_key.yaml"), "terrain.colour", d);
}

TEST(CliImport, ForestMeshWithSdfObstacles) {
  if (!have_forest()) GTEST_SKIP() << "shared data not found at " << forest_dir() << ": skipping the real forest scene";
  TempDir d;
  const CliResult r = run_cli("world import " + forest_dir() + "/forest_terrain.dae -o " + d.file("forest.yaml") +
                              " --resolution 0.1 --sdf " + forest_dir() + "/map_forest.world");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["obstacles"].get<int>(), 13);
  EXPECT_EQ(j["format"], "mesh");
  EXPECT_NEAR(j["size_m"][0].get<double>(), 12.0, 0.2);
  EXPECT_NEAR(j["size_m"][1].get<double>(), 12.0, 0.2);
  EXPECT_NEAR(j["z_min"].get<double>(), 0.06, 0.05);
  EXPECT_NEAR(j["z_max"].get<double>(), 1.54, 0.05);
  const capbench::World w = capbench::load_world(d.file("forest.yaml"));
  ASSERT_EQ(w.trees.size(), 13u);
  // The chosen task keeps clear of every trunk and lies on gentle ground.
  const auto& t = w.tasks.at(0);
  EXPECT_NO_THROW(w.check_position(t.start.x, t.start.y, 0.5, "start"));
  EXPECT_NO_THROW(w.check_position(t.goal_x, t.goal_y, 0.5, "goal"));
  EXPECT_LT(w.ground.slope_rad(t.start.x, t.start.y) * 180 / M_PI, 25.0);
  EXPECT_GT(j["tasks"][0]["straight_line_m"].get<double>(), 8.0);
}

TEST(CliImport, ForestPointCloud) {
  if (!have_forest()) GTEST_SKIP() << "shared data not found at " << forest_dir() << ": skipping the real forest scene";
  TempDir d;
  const CliResult r = run_cli("world import " + forest_dir() + "/forest.pcd -o " + d.file("pcd.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "pcd-binary");
  EXPECT_EQ(j["source_points"].get<int>(), 141068);
  EXPECT_NEAR(j["resolution_m"].get<double>(), 0.1, 1e-12);
  EXPECT_GT(j["holes_filled"].get<int>(), 0);
}
