#include <gtest/gtest.h>

#include <cmath>

#include "baseline_test_util.hpp"
#include "capbench/baselines/traversability.hpp"
#include "capbench/worlds/error.hpp"
#include "settings_check.hpp"

using namespace capbench;
using namespace capbench::testing;

TEST(Traversability, FlatGroundIsFreeAndOffMapIsUntraversable) {
  const TerrainMap m = make_map(10.0, 0.1, [](double, double) { return 0.3; });
  TraversabilityConfig cfg;
  const Traversability t = putn_traversability(m, 5.0, 5.0, cfg);
  EXPECT_NEAR(t.tau, 0.0, 1e-12);
  EXPECT_NEAR(t.slope_deg, 0.0, 1e-9);
  // PUTN's window: int(0.5 / 0.1f) = 4 cells each side (0.1f is a hair above 0.1), 9 x 9.
  EXPECT_EQ(t.points, 81u);
  EXPECT_EQ(t.columns, 81u);
  EXPECT_TRUE(t.fitted);
  TraversabilityConfig round = cfg;
  round.window_rounding = WindowRounding::kRound;  // the nearest count: 5 cells, 11 x 11
  EXPECT_EQ(putn_traversability(m, 5.0, 5.0, round).points, 121u);
  EXPECT_EQ(traversability_window_cells(cfg, 0.1), 4);
  EXPECT_EQ(traversability_window_cells(round, 0.1), 5);
  cfg.fit_radius_m = 0.6;  // PUTN's real-scene radius: int(0.6 / 0.1f) = 5
  EXPECT_EQ(traversability_window_cells(cfg, 0.1), 5);
  cfg.fit_radius_m = 0.5;
  EXPECT_DOUBLE_EQ(putn_traversability(m, -1.0, 5.0, cfg).tau, 1.0);
  // At the map edge part of the window is empty: PUTN's sparsity raises tau.
  EXPECT_GT(putn_traversability(m, 0.0, 0.0, cfg).tau, 0.5);
}

TEST(Traversability, TauIsMonotoneInSlopeAndMeasuresTheSlope) {
  const TraversabilityConfig cfg;
  double prev = -1.0;
  for (double deg = 0.0; deg <= 45.0; deg += 2.5) {
    const double t = std::tan(deg * M_PI / 180.0);
    const TerrainMap m = make_map(10.0, 0.1, [t](double x, double y) { return 0.6 * t * x + 0.8 * t * y; });
    const Traversability tr = putn_traversability(m, 5.0, 5.0, cfg);
    if (tr.tau < 1.0) {
      EXPECT_GT(tr.tau, prev) << deg;
      EXPECT_NEAR(tr.slope_deg, deg, 1e-6);
      // On a plane only the slope term is left (and sparsity once the band clips corners).
      EXPECT_NEAR(tr.flatness, 0.0, 1e-12);
    } else {
      EXPECT_GE(tr.tau, prev) << deg;
    }
    prev = tr.tau;
  }
  EXPECT_DOUBLE_EQ(prev, 1.0);
}

// How the indicators combine: tau = w_total (w_flatness flatness + w_slope slope_deg +
// w_sparsity sparsity), clipped to 1, with PUTN's slope weight 0.1 per degree (its
// simulation config) or capbench's earlier 1/35.
TEST(Traversability, SlopeWeightIsPutnsAndTheOldOneIsASwitch) {
  const double t5 = std::tan(5.0 * M_PI / 180.0);
  const TerrainMap m5 = make_map(10.0, 0.1, [t5](double x, double) { return t5 * x; });
  TraversabilityConfig cfg;
  EXPECT_DOUBLE_EQ(cfg.w_slope_per_deg, 0.1);
  EXPECT_NEAR(putn_traversability(m5, 5.0, 5.0, cfg).tau, 0.5, 1e-6);  // 0.1 x 5 deg
  cfg.w_total = 0.5;                                                    // PUTN's real-scene w_fit_plane
  EXPECT_NEAR(putn_traversability(m5, 5.0, 5.0, cfg).tau, 0.25, 1e-6);
  cfg.w_total = 1.0;
  cfg.w_slope_per_deg = 1.0 / 35.0;  // pf_rrt.preset = capbench
  EXPECT_NEAR(putn_traversability(m5, 5.0, 5.0, cfg).tau, 5.0 / 35.0, 1e-6);
  // Beyond 10 deg PUTN's weight saturates tau; the old one grades on to 35 deg.
  const double t12 = std::tan(12.0 * M_PI / 180.0);
  const TerrainMap m12 = make_map(10.0, 0.1, [t12](double x, double) { return t12 * x; });
  EXPECT_NEAR(putn_traversability(m12, 5.0, 5.0, cfg).tau, 12.0 / 35.0, 1e-6);
  EXPECT_DOUBLE_EQ(putn_traversability(m12, 5.0, 5.0, TraversabilityConfig{}).tau, 1.0);
}

// PUTN's spread test (conv_thre) on a plane and on a flat patch with three stones (tall
// samples: empty columns). Window 9 x 9 = 81 columns at (5, 5); three empty columns give
// ratio 3/81, inside (0.02, 0.05): the ramp (3/81 - 0.02) / 0.03 = 0.5679 applies only if
// 1 / S > 0.1152, S = d_0^2 sum d_k^2 / 16 with d = i - j of the window offsets and d_0 of
// the first empty column in PUTN's order (x offset, then y offset).
TEST(Traversability, SpreadTestDecidesTheSparsityRamp) {
  const auto stones = [](std::vector<std::pair<int, int>> at) {
    return make_map(10.0, 0.1, [at](double x, double y) {
      for (const auto& [di, dj] : at)
        if (std::abs(x - (5.0 + 0.1 * di)) < 1e-6 && std::abs(y - (5.0 + 0.1 * dj)) < 1e-6) return 1.0;
      return 0.0;
    });
  };
  const TraversabilityConfig putn;
  TraversabilityConfig none;
  none.spread_test = SpreadTest::kNone;
  const double ramp = (3.0 / 81.0 - 0.02) / 0.03;

  const Traversability plane = putn_traversability(stones({}), 5.0, 5.0, putn);
  EXPECT_EQ(plane.empty_columns, 0u);
  EXPECT_DOUBLE_EQ(plane.spread, 0.0);
  EXPECT_DOUBLE_EQ(plane.sparsity, 0.0);
  EXPECT_NEAR(plane.tau, 0.0, 1e-12);

  // First empty column (-3, -3) on the diagonal: d_0 = 0, S = 0, the ramp applies.
  const TerrainMap a = stones({{2, 1}, {3, -1}, {-3, -3}});
  const Traversability ta = putn_traversability(a, 5.0, 5.0, putn);
  EXPECT_EQ(ta.empty_columns, 3u);
  EXPECT_EQ(ta.points, 78u);
  EXPECT_DOUBLE_EQ(ta.spread, 0.0);
  EXPECT_NEAR(ta.sparsity, ramp, 1e-12);
  EXPECT_NEAR(ta.tau, ramp, 1e-9);  // the ground between the stones is flat

  // First empty column (-3, 2): d_0 = -5; d = -5, 1, 4: S = 25 * 42 / 16 = 65.625,
  // 1 / S = 0.0152 < 0.1152: no sparsity.
  const TerrainMap b = stones({{2, 1}, {3, -1}, {-3, 2}});
  const Traversability tb = putn_traversability(b, 5.0, 5.0, putn);
  EXPECT_DOUBLE_EQ(tb.spread, 25.0 * 42.0 / 16.0);
  EXPECT_DOUBLE_EQ(tb.sparsity, 0.0);
  EXPECT_NEAR(tb.tau, 0.0, 1e-9);
  // A threshold below 1 / S lets it through.
  TraversabilityConfig low = putn;
  low.conv_threshold = 0.015;
  EXPECT_NEAR(putn_traversability(b, 5.0, 5.0, low).sparsity, ramp, 1e-12);
  // Without the test (capbench's earlier rule) both patches take the ramp.
  EXPECT_NEAR(putn_traversability(a, 5.0, 5.0, none).sparsity, ramp, 1e-12);
  EXPECT_NEAR(putn_traversability(b, 5.0, 5.0, none).sparsity, ramp, 1e-12);

  // Four stones: 4/81 = 0.0494 is still inside; five, 0.0617 > ratio_max, sparsity 1
  // whatever the spread.
  const TerrainMap c = stones({{2, 1}, {3, -1}, {-3, 2}, {1, 3}, {-2, -4}});
  EXPECT_DOUBLE_EQ(putn_traversability(c, 5.0, 5.0, putn).sparsity, 1.0);
  EXPECT_DOUBLE_EQ(putn_traversability(c, 5.0, 5.0, putn).tau, 1.0);
}

TEST(Traversability, RoughGroundCostsMoreThanSmoothGround) {
  const TraversabilityConfig cfg;
  const TerrainMap smooth = make_map(10.0, 0.1, [](double, double) { return 0.0; });
  const TerrainMap rough = make_map(10.0, 0.1, [](double x, double y) {
    return 0.12 * ((static_cast<int>(std::lround(x * 10 + y * 10)) % 2) ? 1.0 : -1.0);
  });
  EXPECT_GT(putn_traversability(rough, 5.0, 5.0, cfg).flatness, 1e-5);
  EXPECT_GT(putn_traversability(rough, 5.0, 5.0, cfg).tau, putn_traversability(smooth, 5.0, 5.0, cfg).tau);
}

TEST(Traversability, ConfigSetAndValidate) {
  TraversabilityConfig c;
  c.set("fit_radius_m", "0.6");
  EXPECT_DOUBLE_EQ(c.fit_radius_m, 0.6);
  EXPECT_THROW(c.set("nonsense", "1"), InputError);
  EXPECT_THROW(c.set("w_total", "abc"), InputError);
  try {
    c.set("spread_test", "covariance");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "traversability.spread_test");
  }
  c.set("spread_test", "none");
  EXPECT_EQ(c.spread_test, SpreadTest::kNone);
  c.ratio_max = 0.01;  // below ratio_min
  try {
    c.validate("pf_rrt.traversability");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.traversability.ratio_max");
    EXPECT_NE(e.rule().find("ratio_min"), std::string::npos) << e.rule();
  }
  c.ratio_max = 0.05;
  c.ratio_min = 1.0;  // [0, 1)
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "traversability.ratio_min");
    EXPECT_NE(e.rule().find("[0, 1)"), std::string::npos) << e.rule();
  }
}

TEST(Traversability, SettingsDeclareEveryFieldAndRoundTrip) {
  TraversabilityConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  EXPECT_EQ(keys.size(), 11u);
  for (const char* k : {"fit_radius_m", "window_rounding", "vertical_band_m", "w_total", "w_flatness",
                        "w_slope_per_deg", "w_sparsity", "ratio_min", "ratio_max", "spread_test", "conv_threshold"})
    EXPECT_TRUE(has_key(keys, k)) << k;
  expect_unknown_key([&] { c.set("fit_radius", "0.6"); }, "traversability.fit_radius");
  c.fit_radius_m = 0.55;
  c.w_slope_per_deg = 1.0 / 30.0;
  c.ratio_max = 0.2;
  c.spread_test = SpreadTest::kNone;
  c.window_rounding = WindowRounding::kRound;
  expect_round_trip(c, [](TraversabilityConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  EXPECT_NO_THROW(TraversabilityConfig{}.validate());
}
