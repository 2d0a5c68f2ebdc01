// Metrics on synthetic time series whose answers are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "capbench/experiments/metrics.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// n+1 samples at step dt, filled by f(sample&, t).
template <class F>
TimeSeries series(int n, double dt, F f) {
  TimeSeries s(n + 1);
  for (int k = 0; k <= n; ++k) {
    s[k].t = k * dt;
    f(s[k], s[k].t);
  }
  return s;
}

TEST(Metrics, UpsilonIsTheSumOfPeakAbsoluteRollAndPitch) {
  // roll = 0.1 sin(t) peaks at 0.1; pitch = -0.25 + 0.05 t on [0, 4] peaks at |-0.25|.
  const auto s = series(4000, 0.001, [](EpisodeSample& p, double t) {
    p.roll = 0.1 * std::sin(t);
    p.pitch = -0.25 + 0.05 * t;
  });
  EXPECT_NEAR(max_abs_roll(s), 0.1, 1e-6);
  EXPECT_DOUBLE_EQ(max_abs_pitch(s), 0.25);
  EXPECT_NEAR(upsilon(s), 0.35, 1e-6);
  EXPECT_EQ(upsilon({}), 0.0);
}

TEST(Metrics, UpsilonUsesAbsoluteValuesNotRanges) {
  // A constant tilt counts fully: deviation from level, not peak-to-peak.
  const auto s = series(10, 0.1, [](EpisodeSample& p, double) {
    p.roll = -0.2;
    p.pitch = 0.3;
  });
  EXPECT_DOUBLE_EQ(upsilon(s), 0.5);
}

TEST(Metrics, TimeToGoalIsTheFirstSampleWithinEta) {
  // Straight line at 0.8 m/s from x = 0 towards a goal at x = 10: within 0.3 m at
  // t = 9.7 / 0.8 = 12.125 s (a sample time at dt = 0.001 s).
  const auto s = series(20000, 0.001, [](EpisodeSample& p, double t) { p.x = 0.8 * t; });
  const auto T = time_to_goal(s, 10.0, 0.0, 0.3);
  ASSERT_TRUE(T.has_value());
  EXPECT_NEAR(*T, 12.125, 1.5e-3);
  EXPECT_FALSE(time_to_goal(s, 10.0, 5.0, 0.3).has_value());
}

TEST(Metrics, PathLengthOfACircleAndOfAStandstill) {
  // One full circle of radius 2: 4 pi to within the chord error of 1000 segments.
  const auto s = series(1000, 0.01, [](EpisodeSample& p, double t) {
    p.x = 2.0 * std::cos(2 * kPi * t / 10.0);
    p.y = 2.0 * std::sin(2 * kPi * t / 10.0);
  });
  EXPECT_NEAR(path_length(s), 4 * kPi, 1e-4);
  const auto still = series(100, 0.01, [](EpisodeSample& p, double) { p.x = 3.0; });
  EXPECT_EQ(path_length(still), 0.0);
}

TEST(Metrics, MinimumStabilityMarginAndTimeWithHZero) {
  // H = 0 on [2, 3.5): 1.5 s; margin minimum 0.1 at t = 3.
  const auto s = series(1000, 0.01, [](EpisodeSample& p, double t) {
    p.H = (t >= 2.0 - 1e-9 && t < 3.5 - 1e-9) ? 0.0 : 1.0;
    p.stability_margin = 0.1 + std::abs(t - 3.0);
  });
  EXPECT_NEAR(time_with_h_zero(s), 1.5, 1e-9);
  EXPECT_NEAR(min_stability_margin(s), 0.1, 1e-12);
  EXPECT_TRUE(std::isinf(min_stability_margin({})));
}

TEST(Metrics, StuckWhenCommandedButNotMoving) {
  // Moves at 0.5 m/s until t = 4, then stays (commanded) with a 1 mm wobble: the net
  // progress over the last 5 s, 0.5 (9 - t) m, drops below 5 cm at t = 8.9.
  const auto s = series(15000, 0.001, [](EpisodeSample& p, double t) {
    p.cmd_v = 0.5;
    p.x = t < 4.0 ? 0.5 * t : 2.0 + 0.001 * std::sin(10 * t);
  });
  const auto t = detect_stuck(s, 5.0, 0.05);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 8.9, 0.005);
}

TEST(Metrics, NotStuckWhenMovingSlowlyOrWhenNotCommanded) {
  // 2 cm/s: 10 cm per 5 s window, more than 5 cm of progress.
  const auto slow = series(20000, 0.001, [](EpisodeSample& p, double t) {
    p.cmd_v = 0.3;
    p.x = 0.02 * t;
  });
  EXPECT_FALSE(detect_stuck(slow, 5.0, 0.05).has_value());
  // Standing with a zero command is waiting, not being stuck.
  const auto idle = series(20000, 0.001, [](EpisodeSample& p, double) { p.cmd_v = 0.0; });
  EXPECT_FALSE(detect_stuck(idle, 5.0, 0.05).has_value());
  // A command dropped for one sample at t = 8 restarts the window: stuck at 13, not 8.9.
  const auto gap = series(20000, 0.001, [](EpisodeSample& p, double t) {
    p.cmd_v = std::abs(t - 8.0) < 1e-6 ? 0.0 : 0.5;
    p.x = t < 4.0 ? 0.5 * t : 2.0;
  });
  const auto t = detect_stuck(gap, 5.0, 0.05);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 13.0, 0.01);
}

TEST(Metrics, LatencyStatsNearestRank) {
  std::vector<double> v;
  for (int k = 1; k <= 100; ++k) v.push_back(101 - k);  // 100..1, unsorted input
  const auto s = latency_stats(v);
  EXPECT_EQ(s.count, 100);
  EXPECT_DOUBLE_EQ(s.mean, 50.5);
  EXPECT_DOUBLE_EQ(s.p95, 95.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  const auto one = latency_stats({7.0});
  EXPECT_DOUBLE_EQ(one.p95, 7.0);
  EXPECT_EQ(latency_stats({}).count, 0);
}

}  // namespace
}  // namespace capbench
