// CPU-side meshes: level of detail, hazard colouring, pies, projection, tree meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../support/temp_dir.hpp"
#include "capbench/render/geometry.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(RenderGeometry, LevelOfDetailMeetsTheTriangleBudget) {
  GridGeometry g;
  g.nx = g.ny = 401;  // 40 x 40 m at 0.1 m: 320,000 triangles at full detail
  EXPECT_EQ(terrain_stride(g, 400000), 1);
  EXPECT_EQ(terrain_stride(g, 150000), 2);  // 2 * 200 * 200 = 80,000
  EXPECT_EQ(terrain_stride(g, 80000), 2);
  EXPECT_EQ(terrain_stride(g, 79999), 3);
  const Heightfield h(g, std::vector<double>(401 * 401, 0.5));
  for (const int budget : {1000, 20000, 150000}) {
    const Mesh m = terrain_mesh(h, 35.0, budget, Style{});
    EXPECT_LE(m.triangle_count(), static_cast<std::size_t>(budget));
    EXPECT_GT(m.triangle_count(), static_cast<std::size_t>(budget) / 4);
    // The mesh keeps the grid's full extent.
    float xmax = 0, ymax = 0;
    for (const Vertex& v : m.vertices) {
      xmax = std::max(xmax, v.position[0]);
      ymax = std::max(ymax, v.position[1]);
      EXPECT_FLOAT_EQ(v.position[2], 0.5f);
    }
    EXPECT_FLOAT_EQ(xmax, 40.0f);
    EXPECT_FLOAT_EQ(ymax, 40.0f);
  }
}

TEST(RenderGeometry, HazardColourMarksSlopesAboveTheLimitEvenWhenDecimated) {
  // A single 60 deg step row at x = 5.05 on otherwise flat ground.
  GridGeometry g;
  g.nx = g.ny = 101;
  std::vector<double> z(101 * 101, 0.0);
  for (int j = 0; j < 101; ++j)
    for (int i = 51; i < 101; ++i) z[static_cast<std::size_t>(j) * 101 + i] = 0.1 * std::tan(60.0 * kPi / 180.0);
  const Heightfield h(g, z);
  const Style st;
  const Mesh m = terrain_mesh(h, 35.0, 5000, st);  // stride 3: the step falls between kept samples
  ASSERT_GT(terrain_stride(g, 5000), 1);
  int hazard = 0, flat = 0;
  for (const Vertex& v : m.vertices) {
    if (v.colour[0] == st.terrain_hazard[0] && v.colour[1] == st.terrain_hazard[1]) ++hazard;
    if (v.colour[0] == st.terrain_flat[0] && v.colour[1] == st.terrain_flat[1]) ++flat;
    if (v.position[0] < 4.0f || v.position[0] > 6.0f) {
      EXPECT_EQ(v.colour[1], st.terrain_flat[1]);
    }
  }
  EXPECT_GT(hazard, 0);
  EXPECT_GT(flat, hazard);
}

TEST(RenderGeometry, HeadingInPlaneProjectsOntoTheYaw) {
  const Eigen::Vector3d n = Eigen::Vector3d(-0.5, 0.3, 1.0).normalized();
  for (double yaw = -3.0; yaw < 3.2; yaw += 0.4) {
    const Eigen::Vector3d d = heading_in_plane(yaw, n);
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    EXPECT_NEAR(d.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(std::atan2(d.y(), d.x()), yaw, 1e-12);
  }
}

TEST(RenderGeometry, PieSectorsRunCounterClockwiseFromPlusX) {
  Pie pie;
  pie.sector_traversable = {true, false, false, false};  // only [0, 90) deg is green
  Style st;
  Mesh m;
  add_pie(m, pie, 64, st);
  int green_q1 = 0, green_other = 0;
  for (const Vertex& v : m.vertices)
    if (v.colour[1] == st.pie_ok[1] && (v.position[0] != 0 || v.position[1] != 0)) {
      const double a = std::atan2(v.position[1], v.position[0]);
      (a >= -1e-6 && a <= kPi / 2 + 1e-6 ? green_q1 : green_other)++;
    }
  EXPECT_GT(green_q1, 0);
  EXPECT_EQ(green_other, 0);
}

TEST(RenderGeometry, ProjectionPutsTheTargetAtTheImageCentre) {
  Camera c;
  c.eye = {1, 2, 3};
  c.target = {4, -2, 0.5};
  const auto p = c.project(c.target, 640, 480);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 320.0, 1e-9);
  EXPECT_NEAR(p->y, 240.0, 1e-9);
  EXPECT_FALSE(c.project(c.eye - (c.target - c.eye), 640, 480).has_value());  // behind the eye
  // Up in the world is up in the image.
  const auto above = c.project(c.target + Eigen::Vector3d(0, 0, 0.5), 640, 480);
  ASSERT_TRUE(above.has_value());
  EXPECT_LT(above->y, 240.0);
}

TEST(RenderGeometry, TopCameraFramesTheWholeGrid) {
  GridGeometry g;
  g.nx = 401;
  g.ny = 201;
  const Camera c = top_camera(g, -1.0, 3.0, 16.0 / 9.0);
  for (const auto& corner : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(40, 20, 3), Eigen::Vector3d(0, 20, -1)}) {
    const auto p = c.project(corner, 1280, 720);
    ASSERT_TRUE(p.has_value());
    EXPECT_GE(p->x, 0.0);
    EXPECT_LE(p->x, 1280.0);
  }
  // +x is to the right and +y up in the image.
  EXPECT_LT(c.project({1, 10, 0}, 1280, 720)->x, c.project({2, 10, 0}, 1280, 720)->x);
  EXPECT_GT(c.project({20, 1, 0}, 1280, 720)->y, c.project({20, 2, 0}, 1280, 720)->y);
}

TEST(RenderGeometry, TreeMeshesComeZUpWithTheirBaseOnTheGround) {
  const std::string pine = capbench::testing::shared_data_dir() + "/uneven-planner-forest/pine_tree.dae";
  if (!std::filesystem::exists(pine)) GTEST_SKIP() << "shared data absent: " << pine;
  const Mesh m = load_mesh(pine, true, Style{});
  float zmin = 1e9f, zmax = -1e9f, rmax = 0;
  for (const Vertex& v : m.vertices) {
    zmin = std::min(zmin, v.position[2]);
    zmax = std::max(zmax, v.position[2]);
    rmax = std::max(rmax, std::hypot(v.position[0], v.position[1]));
  }
  EXPECT_FLOAT_EQ(zmin, 0.0f);
  EXPECT_NEAR(zmax, 5.08, 0.05);  // the pine is 5.1 m tall (data README)
  EXPECT_LT(rmax, 2.5f);
  EXPECT_EQ(m.triangle_count(), 676u);
}

TEST(RenderGeometry, UnreadableMeshIsAnInputError) {
  capbench::testing::TempDir tmp;
  const std::string bad = tmp.write("tree.dae", "not a mesh");
  EXPECT_THROW(load_mesh(bad, true, Style{}), InputError);
  EXPECT_THROW(load_mesh(tmp.file("missing.obj"), true, Style{}), InputError);
}

}  // namespace
}  // namespace capbench::render
