// The local elevation map against closed-form heights, and the sensor noise streams.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"

namespace capbench::testing {
namespace {

TEST(SimMap, MatchesClosedFormHeightsWithinOneMillimetre) {
  const Waves surface;
  const World w = world_from(surface, 20.0);
  Simulation sim(w, scout(), SimConfig{}, {9.0, 11.0, 0.4});
  const Heightfield m = sim.local_map();
  const auto& g = m.geometry();
  EXPECT_EQ(g.nx, 81);
  EXPECT_EQ(g.ny, 81);
  // Centred on the sample nearest the robot's (centre of mass) position.
  const SimState st = sim.state();
  EXPECT_NEAR(g.origin_x, std::round(st.pose.x / 0.1) * 0.1 - 4.0, 1e-9);
  EXPECT_NEAR(g.origin_y, std::round(st.pose.y / 0.1) * 0.1 - 4.0, 1e-9);
  double worst = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) worst = std::max(worst, std::fabs(m.at(i, j) - surface.height(g.x_of(i), g.y_of(j))));
  EXPECT_LT(worst, 1e-3);
  std::printf("local map vs closed form: max error %.2e m over %d cells\n", worst, g.nx * g.ny);
}

TEST(SimMap, MovingMapStaysExactAndClipsAtTheBorder) {
  const Waves surface;
  const World w = world_from(surface, 20.0);
  Simulation sim(w, scout(), SimConfig{}, {3.0, 10.0, 0.0});
  const Heightfield first = sim.local_map();  // clipped: the robot is 3 m from the west edge
  EXPECT_NEAR(first.geometry().origin_x, 0.0, 1e-9);
  EXPECT_EQ(first.geometry().nx, 71);
  sim.set_command(0.8, 0.0);
  sim.run_until(3.0);
  const Heightfield m = sim.local_map();  // cached cells and newly cast ones together
  const auto& g = m.geometry();
  EXPECT_NEAR(g.origin_x + g.size_x() / 2, sim.state().pose.x, 0.051);
  double worst = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) worst = std::max(worst, std::fabs(m.at(i, j) - surface.height(g.x_of(i), g.y_of(j))));
  EXPECT_LT(worst, 1e-3);
}

TEST(SimMap, CoarserResolutionSamplesTheSameSurface) {
  const World w = world_from(TiltedPlane(0.2, -0.1, 0.5), 20.0);
  SimConfig cfg;
  cfg.map_resolution_m = 0.25;
  cfg.map_size_m = 6.0;
  Simulation sim(w, scout(), cfg, {10.0, 10.0, 0.0});
  const Heightfield m = sim.local_map();
  EXPECT_EQ(m.geometry().nx, 25);
  for (int j = 0; j < m.ny(); ++j)
    for (int i = 0; i < m.nx(); ++i) {
      const double x = m.geometry().x_of(i), y = m.geometry().y_of(j);
      ASSERT_NEAR(m.at(i, j), 0.5 + 0.2 * x - 0.1 * y, 1e-3);  // planes are exact between samples too
    }
}

TEST(SimMap, TreesShowAsTallCells) {
  World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  w.trees.push_back({12.0, 10.0, 0.33, 4.0, ""});  // no sample lies exactly on the trunk's surface
  Simulation sim(w, scout(), SimConfig{}, {9.0, 10.0, 0.0});
  const Heightfield m = sim.local_map();
  const auto& g = m.geometry();
  const int ti = g.nearest_i(12.0), tj = g.nearest_j(10.0);
  EXPECT_NEAR(m.at(ti, tj), 4.0, 1e-3);
  EXPECT_NEAR(m.at(ti + 3, tj), 4.0, 1e-3);   // 0.3 m from the axis: inside the trunk
  EXPECT_NEAR(m.at(ti + 4, tj), 0.0, 1e-3);   // 0.4 m: outside
  EXPECT_NEAR(m.at(g.nearest_i(9.0), tj), 0.0, 1e-3);  // the robot itself is not mapped
  // Same cells as the terrain model's own burnt-in map.
  const Heightfield ref = w.mapped_heights();
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      ASSERT_NEAR(m.at(i, j), ref.height(g.x_of(i), g.y_of(j)), 1e-3) << g.x_of(i) << ", " << g.y_of(j);
}

TEST(SimMap, NoiseHasTheConfiguredSpreadAndIsSeeded) {
  const World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  SimConfig cfg;
  cfg.map_noise_m = 0.02;
  Simulation a(w, scout(), cfg, {10.0, 10.0, 0.0}), b(w, scout(), cfg, {10.0, 10.0, 0.0});
  const Heightfield ma = a.local_map(), mb = b.local_map();
  double s2 = 0.0, mean = 0.0;
  for (double z : ma.data()) {
    mean += z;
    s2 += z * z;
  }
  const double n = static_cast<double>(ma.data().size());
  mean /= n;
  const double sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
  EXPECT_EQ(ma.data(), mb.data());
  cfg.seed = 2;
  Simulation c(w, scout(), cfg, {10.0, 10.0, 0.0});
  EXPECT_NE(c.local_map().data(), ma.data());
}

TEST(SimState, ImuNoiseIsSeededAndTruthIsNot) {
  const World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  SimConfig cfg;
  cfg.imu_noise_rad = 0.01;
  Simulation a(w, scout(), cfg, {10.0, 10.0, 0.0}), b(w, scout(), cfg, {10.0, 10.0, 0.0});
  double s2 = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const SimState sa = a.sensed_state(), sb = b.sensed_state();
    ASSERT_EQ(sa.roll, sb.roll);
    s2 += (sa.roll - a.state().roll) * (sa.roll - a.state().roll);
  }
  EXPECT_NEAR(std::sqrt(s2 / n), 0.01, 0.001);
  EXPECT_EQ(a.state().roll, b.state().roll);
}

TEST(SimState, ReportsSlopeAsRollAndPitch) {
  const World w = slope_world(15.0);
  Simulation up(w, scout(), SimConfig{}, {10.0, 10.0, 0.0}), side(w, scout(), SimConfig{}, {10.0, 10.0, M_PI / 2});
  up.run_until(1.0);
  side.run_until(1.0);
  // Nose uphill: ZYX pitch is negative when the nose points up.
  EXPECT_NEAR(up.state().pitch, -15.0 * M_PI / 180.0, 0.01);
  EXPECT_NEAR(up.state().roll, 0.0, 0.01);
  EXPECT_NEAR(std::fabs(side.state().roll), 15.0 * M_PI / 180.0, 0.01);
  EXPECT_NEAR(side.state().pitch, 0.0, 0.01);
}

}  // namespace
}  // namespace capbench::testing
