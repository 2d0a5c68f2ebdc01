// The suite's route check (route_check.hpp) on generated terrain with known answers.
#include "capbench/worlds/route_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "capbench/worlds/generators.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {
namespace {

TerrainMap terrain(const std::string& yaml) {
  YamlReader r(YAML::Load(yaml), "<test>", "terrain");
  GeneratedTerrain t = generate_terrain(r);
  r.finish();
  return TerrainMap(std::move(t.ground));
}

TEST(RouteCheck, FlatGroundIsAStraightRoute) {
  const TerrainMap m = terrain("{generator: plane, size: [20, 10], resolution: 0.1}");
  const RouteCheck r = check_route(m, {2.1, 5.1}, {18.1, 5.1});
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_NEAR(r.straight_m, 16.0, 1e-12);
  EXPECT_NEAR(r.detour_ratio, 1.0, 1e-9);  // start and goal at cell centres on one row
  EXPECT_EQ(r.straight_max_slope_deg, 0.0);
  EXPECT_EQ(r.obstacle_density, 0.0);
  // The footprint keeps 0.6 m off the map edge: (0.6 + 0.2 cells) in from every side.
  EXPECT_NEAR(r.passable_fraction, (100.0 - 2 * 3) * (50.0 - 2 * 3) / (100.0 * 50.0), 1e-12);
}

TEST(RouteCheck, ARidgeIsCrossedOnlyThroughItsPass) {
  // A 1.2 m ridge at x = 3 with 41.6 deg flanks, far above the 20 deg limit: with a pass
  // (its floor 0.18 m, flanks 0.18 x 4/3 / 1.8 -> 7.6 deg) the route goes through it,
  // without one there is none.
  const std::string base =
      "{generator: ridges, size: [6, 14], resolution: 0.05, seed: 3, ridge_spacing: 6, ridge_height: 1.2, "
      "ridge_half_width: 1.8, ravine_depth: 0, undulation: 0, roughness: 0, pass_width: 2.0, ";
  const TerrainMap closed = terrain(base + "passes: 0}");
  const RouteCheck none = check_route(closed, {0.7, 7.0}, {5.3, 7.0});
  EXPECT_FALSE(none.found);
  EXPECT_NE(none.why.find("no passable route"), std::string::npos) << none.why;
  const TerrainMap open = terrain(base + "passes: 1}");
  // Find the pass (the lowest point of the crest line), and drive across the ridge far
  // from it, where the crest is whole.
  double pass_y = 0.0, lo = 1e9;
  for (double y = 0.0; y <= 14.0; y += 0.05)
    if (open.height(3.0, y) < lo) lo = open.height(3.0, y), pass_y = y;
  EXPECT_NEAR(lo, 1.2 * 0.15, 1e-9);
  const double y = pass_y > 7.0 ? 2.5 : 11.5;
  EXPECT_NEAR(open.height(3.0, y), 1.2, 1e-9);
  const RouteCheck r = check_route(open, {0.7, y}, {5.3, y});
  ASSERT_TRUE(r.found) << r.why;
  double crossing = -1.0;
  for (std::size_t k = 1; k < r.route.size(); ++k)
    if ((r.route[k - 1].x() - 3.0) * (r.route[k].x() - 3.0) <= 0.0) crossing = r.route[k].y();
  // It crosses in the pass: within its notch (2 m floor) and flanks (1 m each side),
  // where the crest is low enough for 20 deg flanks: 4/3 c / 1.8 <= tan 20 deg, c <= 0.49 m.
  EXPECT_NEAR(crossing, pass_y, 2.0);
  EXPECT_LE(open.height(3.0, crossing), 0.75 * 1.8 * std::tan(20.0 * M_PI / 180.0) + 0.01);
  EXPECT_GT(r.straight_max_slope_deg, 40.0);
  EXPECT_GT(r.detour_ratio, 1.5);
}

TEST(RouteCheck, TheSlopeLimitDecides) {
  // Terraces of 0.3 m: on faces of 0.4 m run the steepest slope is 54.6 deg (blocked);
  // on 2.5 m it is atan(15/8 x 0.3 / 2.5) = 12.7 deg (passable under 20, not under 10).
  const std::string base =
      "{generator: terraces, size: [12, 6], resolution: 0.05, terrace_width: 3, step_height: 0.3, jitter: 0, "
      "undulation: 0, roughness: 0, ";
  const TerrainMap steep = terrain(base + "step_run: 0.4}");
  EXPECT_FALSE(check_route(steep, {1.1, 3.1}, {10.9, 3.1}).found);
  const TerrainMap gentle = terrain(base + "step_run: 2.5}");
  const RouteCheck r = check_route(gentle, {1.1, 3.1}, {10.9, 3.1});
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_NEAR(r.straight_max_slope_deg, std::atan(15.0 / 8.0 * 0.3 / 2.5) * 180 / M_PI, 0.3);
  RouteCheckConfig strict;
  strict.max_slope_deg = 10.0;
  const RouteCheck s = check_route(gentle, {1.1, 3.1}, {10.9, 3.1}, strict);
  EXPECT_FALSE(s.found);
  // A start on a face is refused as such.
  const RouteCheck on_face = check_route(steep, {3.2, 3.1}, {10.9, 3.1});
  EXPECT_NE(on_face.why.find("start"), std::string::npos) << on_face.why;
}

}  // namespace
}  // namespace capbench
