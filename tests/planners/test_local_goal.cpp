// The local goal of local_goal.hpp: TEB's point on the global path, its heading and
// the band's initialisation along the path, and the walk back to standable ground.
#include <gtest/gtest.h>

#include <cmath>

#include "capbench/planners/local_goal.hpp"
#include "capbench/planners/teb_core.hpp"
#include "plane_map.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A quarter circle of radius 3 m about (4, 1), clockwise from (4, 4) to (7, 1), in 16
// chords of pi/32 each.
GlobalPath quarter_circle() {
  GlobalPath p;
  for (int k = 0; k <= 16; ++k) {
    const double a = kPi / 2 - k * (kPi / 2) / 16;
    p.poses.push_back({4 + 3 * std::cos(a), 1 + 3 * std::sin(a), a - kPi / 2});
  }
  p.spacing = 3 * (kPi / 2) / 16;
  return p;
}

PlanningProblem problem(const TerrainMap& map, const GlobalPath* path, double gx, double gy) {
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {4, 4, 0};
  pb.goal_x = gx;
  pb.goal_y = gy;
  pb.global_path = path;
  return pb;
}

TEST(LocalGoal, OnACurvedPathTheGoalLiesTheLookaheadAlongIt) {
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, -3, 12, 12);
  const GlobalPath path = quarter_circle();
  LocalGoalConfig cfg;
  cfg.lookahead_m = 2.0;
  const LocalGoal lg = choose_local_goal(problem(map, &path, 7, 1), cfg, RobotModel{});
  // The chord of each step is 2 * 3 * sin(pi/64) = 0.29433 m; 2 m of arc is 6 steps
  // (1.76600 m) plus 0.23400 m of the 7th chord, i.e. the fraction 0.79502 of it.
  const double chord = 6 * std::sin(kPi / 64);
  const double f = (2.0 - 6 * chord) / chord;
  const double a6 = kPi / 2 - 6 * kPi / 32, a7 = kPi / 2 - 7 * kPi / 32;
  const double x = 4 + 3 * ((1 - f) * std::cos(a6) + f * std::cos(a7));
  const double y = 1 + 3 * ((1 - f) * std::sin(a6) + f * std::sin(a7));
  EXPECT_TRUE(lg.clamped);
  EXPECT_TRUE(lg.heading_fixed);
  EXPECT_NEAR(lg.goal.x, x, 1e-9);
  EXPECT_NEAR(lg.goal.y, y, 1e-9);
  // Heading: the mean direction of the rest of chord 7 and chords 8 and 9. Chord k
  // (from angle a_{k-1} to a_k) points along -(k - 0.5) pi/32 from +x: the tangent of
  // a clockwise circle at its mid angle.
  const double d7 = -6.5 * kPi / 32;
  const double h = std::atan2(std::sin(d7) + std::sin(d7 - kPi / 32) + std::sin(d7 - 2 * kPi / 32),
                              std::cos(d7) + std::cos(d7 - kPi / 32) + std::cos(d7 - 2 * kPi / 32));
  EXPECT_NEAR(lg.goal.yaw, h, 1e-9);
  // The way holds the path's points 1..6 (point 0 is the robot).
  ASSERT_EQ(lg.way.size(), 6u);
  EXPECT_NEAR(lg.way.front().x, 4 + 3 * std::cos(kPi / 2 - kPi / 32), 1e-12);
  EXPECT_NEAR(lg.way.back().y, 1 + 3 * std::sin(a6), 1e-12);
}

TEST(LocalGoal, ThePathLeavingTheMapEndsTheGoalThere) {
  // A straight path along y = 4 from x = 4 to 20 on a map to x = 8: with the 3 m
  // lookahead the goal is at x = 7; with 10 m it is where the path leaves the map,
  // the margin inside the edge.
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, 0, 8, 8);
  GlobalPath path;
  for (int k = 0; k <= 16; ++k) path.poses.push_back({4.0 + k, 4.0, 0.0});
  LocalGoalConfig cfg;
  EXPECT_NEAR(choose_local_goal(problem(map, &path, 20, 4), cfg, RobotModel{}).goal.x, 7.0, 1e-12);
  cfg.lookahead_m = 10.0;
  const LocalGoal lg = choose_local_goal(problem(map, &path, 20, 4), cfg, RobotModel{});
  EXPECT_NEAR(lg.goal.x, 8.0 - cfg.margin, 1e-12);
  EXPECT_NEAR(lg.goal.yaw, 0.0, 1e-12);
  // Line mode ignores the path: the straight line to the goal, clamped.
  cfg.mode = "line";
  const LocalGoal line = choose_local_goal(problem(map, &path, 20, 8), cfg, RobotModel{});
  EXPECT_FALSE(line.heading_fixed);
  EXPECT_TRUE(line.way.empty());
  EXPECT_NEAR(line.goal.y, 4.0 + 4.0 * (line.goal.x - 4.0) / 16.0, 1e-12);
}

TEST(LocalGoal, AtThePathsEndTheGoalIsTheTasksOwn) {
  const TerrainMap map = testing::plane_map(0.0, 0.0, 0, 0, 8, 8);
  GlobalPath path;
  for (int k = 0; k <= 4; ++k) path.poses.push_back({4.0 + 0.5 * k, 4.0 + 0.25 * k, 0.0});
  PlanningProblem pb = problem(map, &path, 6.0, 5.0);
  const LocalGoal lg = choose_local_goal(pb, LocalGoalConfig{}, RobotModel{});
  EXPECT_FALSE(lg.clamped);
  EXPECT_EQ(lg.goal.x, 6.0);
  EXPECT_EQ(lg.goal.y, 5.0);
  EXPECT_NEAR(lg.goal.yaw, std::atan2(0.25, 0.5), 1e-12);  // the path's final direction
  pb.goal_yaw = 1.0;
  EXPECT_EQ(choose_local_goal(pb, LocalGoalConfig{}, RobotModel{}).goal.yaw, 1.0);
}

TEST(LocalGoal, AClampedGoalOnASteepFaceMovesBackToStandableGround) {
  // Flat to x = 6, then a 45 deg face: the line clamp at x = 7.7 lies on the face. The
  // Scout's contacts stand whatever the heading below atan(0.249 / 0.35) = 35.4 deg,
  // so the goal walks back until its contact plane is below that.
  const TerrainMap map(testing::sampled(0, 0, 8, 8, 0.1, [](double x, double) { return std::max(0.0, x - 6.0); }));
  const RobotModel m;
  EXPECT_TRUE(standable(map, m, 5.0, 4.0));
  EXPECT_FALSE(standable(map, m, 7.0, 4.0));
  const LocalGoal lg = clamp_goal_to_map(map, {4, 4, 0}, 20, 4, std::nullopt, 0.3, m);
  EXPECT_TRUE(lg.moved_to_stand);
  EXPECT_TRUE(lg.standable);
  // The first standable point walking back: the front contacts 0.249 m ahead rise
  // (x + 0.249 - 6) over the 0.498 m wheelbase, which stays below 35.4 deg for
  // x < 6 + 0.498 * 0.249 / 0.35 - 0.249 = 6.1053; a point one sample further is not
  // standable.
  EXPECT_TRUE(standable(map, m, lg.goal.x, lg.goal.y));
  EXPECT_FALSE(standable(map, m, lg.goal.x + 0.1, lg.goal.y));
  EXPECT_LT(lg.goal.x, 6.1053);
  EXPECT_GT(lg.goal.x, 6.1053 - 0.1);
  EXPECT_NEAR(lg.goal.y, 4.0, 1e-12);
  // A 30 deg face is standable: the clamp stays at the edge.
  const TerrainMap gentle(
      testing::sampled(0, 0, 8, 8, 0.1, [](double x, double) { return std::max(0.0, x - 6.0) * std::tan(0.52); }));
  const LocalGoal g2 = clamp_goal_to_map(gentle, {4, 4, 0}, 20, 4, std::nullopt, 0.3, m);
  EXPECT_FALSE(g2.moved_to_stand);
  EXPECT_NEAR(g2.goal.x, 7.7, 1e-12);
}

TEST(LocalGoal, NoStandableGroundOnTheWayIsSaid) {
  const TerrainMap map = testing::plane_map(0.8, 0.0, 0, 0, 8, 8);  // 45.8 deg everywhere
  const LocalGoal lg = clamp_goal_to_map(map, {4, 4, 0}, 20, 4, std::nullopt, 0.3, RobotModel{});
  EXPECT_FALSE(lg.standable);
  EXPECT_NEAR(lg.goal.x, 7.7, 1e-12);
}

TEST(TebCoreInit, TheBandStartsAlongTheWay) {
  // An L-shaped way: (4, 4) -> (6, 4) -> (6, 6). Every pose of the cold-start band lies
  // on one of the two legs, the poses are ordered along the arc, and interior poses
  // are headed along their leg.
  TebConfig c;
  TebCore core(c);
  RobotState s;
  s.pose = {4, 4, 0};
  core.initialise(s, {6, 6, kPi / 2}, true, {{6, 4, 0}});
  const Band& b = core.band();
  ASSERT_GE(b.size(), 5u);
  double last_arc = -1.0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double x = b.poses[k][0], y = b.poses[k][1];
    const bool first_leg = std::abs(y - 4.0) < 1e-12 && x >= 4.0 - 1e-12 && x <= 6.0 + 1e-12;
    const bool second_leg = std::abs(x - 6.0) < 1e-12 && y >= 4.0 - 1e-12 && y <= 6.0 + 1e-12;
    EXPECT_TRUE(first_leg || second_leg) << k << ": " << x << ", " << y;
    const double arc = (x - 4.0) + (y - 4.0);
    EXPECT_GT(arc, last_arc);
    last_arc = arc;
    if (k > 0 && k + 1 < b.size() && x < 6.0 - 1e-9) {
      EXPECT_NEAR(b.poses[k][2], 0.0, 1e-12);
    }
    if (k > 0 && k + 1 < b.size() && y > 4.0 + 1e-9) {
      EXPECT_NEAR(b.poses[k][2], kPi / 2, 1e-12);
    }
  }
  EXPECT_NEAR(b.poses.back()[2], kPi / 2, 1e-12);
  // The whole arc (4 m) at the trapezoid's times: the total time is that of 4 m.
  double T = 0.0;
  for (double d : b.dt) T += d;
  const double vc = c.v_max - c.penalty_epsilon, ac = c.a_max - c.penalty_epsilon;
  EXPECT_NEAR(T, 4.0 / vc + vc / ac, 1e-9);
}

}  // namespace
}  // namespace capbench
