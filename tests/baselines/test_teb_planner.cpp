// The TEB baseline: the core's penalty functions with hand-computed values, its band
// resizing, and the planner's behaviour (straight timed band, trees, via points,
// warm start, presets, config errors).
#include <gtest/gtest.h>

#include <cmath>

#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/teb_terms.hpp"
#include "capbench/worlds/error.hpp"
#include "local_world.hpp"
#include "moving_map.hpp"
#include "settings_check.hpp"

namespace capbench {
namespace {

namespace tt = teb_terms;
using testing::forest_map;
using testing::max_rates;
using testing::min_clearance;

TEST(TebTerms, HingesWithEpsilon) {
  // |x| beyond bound - eps: |0.9| - (0.8 - 0.05) = 0.15.
  EXPECT_NEAR(tt::hinge_abs(0.9, 0.8, 0.05), 0.15, 1e-12);
  EXPECT_NEAR(tt::hinge_abs(-0.9, 0.8, 0.05), 0.15, 1e-12);
  EXPECT_EQ(tt::hinge_abs(0.74, 0.8, 0.05), 0.0);
  // Below bound + eps: 0.55 - 0.3 = 0.25.
  EXPECT_NEAR(tt::hinge_below(0.3, 0.5, 0.05), 0.25, 1e-12);
  EXPECT_EQ(tt::hinge_below(0.6, 0.5, 0.05), 0.0);
}

TEST(TebTerms, HandComputedResiduals) {
  const TebConfig c = TebPlannerConfig::preset("default").teb;
  const double eps = c.penalty_epsilon;
  double r[2];
  {  // 0.3 m in 0.3 s = 1 m/s against v_max 0.8: sqrt(2) * (1 - 0.75).
    const double a[3] = {0, 0, 0}, b[3] = {0.3, 0, 0}, dt = 0.3;
    tt::VelocityTerm{std::sqrt(c.w_velocity), std::sqrt(c.w_omega), c.v_max, c.v_max_backwards, c.omega_max, eps}(
        a, b, &dt, r);
    EXPECT_NEAR(r[0], std::sqrt(2.0) * 0.25, 1e-9);
    EXPECT_NEAR(r[1], 0.0, 1e-12);
  }
  {  // Backwards 0.3 m in 1 s against v_max_backwards 0.2: sqrt(2) * (0.3 - 0.15);
     // turning 1.5 rad in 1 s against omega_max 1: 1 * (1.5 - 0.95).
    const double a[3] = {0, 0, 0}, b[3] = {-0.3, 0, 1.5}, dt = 1.0;
    tt::VelocityTerm{std::sqrt(c.w_velocity), std::sqrt(c.w_omega), c.v_max, c.v_max_backwards, c.omega_max, eps}(
        a, b, &dt, r);
    EXPECT_NEAR(r[0], std::sqrt(2.0) * 0.15, 1e-9);
    EXPECT_NEAR(r[1], 0.55, 1e-9);
  }
  {  // Non-holonomic: (cos 0 + cos pi/2) * 0 - (sin 0 + sin pi/2) * 1 = -1; forward ok.
    const double a[3] = {0, 0, 0}, b[3] = {1, 0, M_PI / 2};
    tt::KinematicsTerm{std::sqrt(c.w_kinematics_nh), std::sqrt(c.w_kinematics_forward)}(a, b, r);
    EXPECT_NEAR(r[0], -std::sqrt(1000.0), 1e-9);
    EXPECT_NEAR(r[1], 0.0, 1e-12);
    // On an arc (both headings bisected by the chord): 1*1 - 1*1 = 0.
    const double b2[3] = {1, 1, M_PI / 2};
    tt::KinematicsTerm{std::sqrt(c.w_kinematics_nh), std::sqrt(c.w_kinematics_forward)}(a, b2, r);
    EXPECT_NEAR(r[0], 0.0, 1e-9);
    // Driving backwards 1 m: forward-drive hinge max(0, 0 - (-1)) = 1, weight 1.
    const double b3[3] = {-1, 0, 0};
    tt::KinematicsTerm{std::sqrt(c.w_kinematics_nh), std::sqrt(c.w_kinematics_forward)}(a, b3, r);
    EXPECT_NEAR(r[1], 1.0, 1e-9);
  }
  {  // v 1/3 -> 1 m/s over (0.3 + 0.3)/2 s: a = 2 (2/3) / 0.6 = 2.2222; 2.2222 - 0.45.
    const double a[3] = {0, 0, 0}, b[3] = {0.1, 0, 0}, cc[3] = {0.4, 0, 0}, d1 = 0.3, d2 = 0.3;
    tt::AccelerationTerm{std::sqrt(c.w_acceleration), std::sqrt(c.w_alpha), c.a_max, c.alpha_max, eps}(a, b, cc, &d1,
                                                                                                        &d2, r);
    EXPECT_NEAR(r[0], 2.0 * (2.0 / 3.0) / 0.6 - 0.45, 1e-6);
    EXPECT_NEAR(r[1], 0.0, 1e-12);
  }
  {  // Obstacle 0.3 m away, min 0.5: sqrt(50) * (0.55 - 0.3).
    const double p[3] = {0.3, 0, 0};
    tt::ObstacleTerm{std::sqrt(c.w_obstacle), 0.0, 0.0, c.min_obstacle_dist, eps}(p, r);
    EXPECT_NEAR(r[0], std::sqrt(50.0) * 0.25, 1e-6);
    const double q[3] = {0.6, 0, 0};
    tt::ObstacleTerm{std::sqrt(c.w_obstacle), 0.0, 0.0, c.min_obstacle_dist, eps}(q, r);
    EXPECT_EQ(r[0], 0.0);
  }
  {  // Time: sqrt(w_time) * dT; the Scout preset weighs it 80.
    const double dt = 0.3;
    tt::TimeTerm{std::sqrt(TebPlannerConfig::preset("scout").teb.w_time)}(&dt, r);
    EXPECT_NEAR(r[0], std::sqrt(80.0) * 0.3, 1e-12);
  }
}

Band band_with(const std::vector<double>& dt) {
  Band b;
  for (std::size_t k = 0; k <= dt.size(); ++k) b.poses.push_back({static_cast<double>(k), 0.0, 0.0});
  b.dt = dt;
  return b;
}

TEST(TebResize, SplitShiftAndMergeByHand) {
  TebCore core(TebPlannerConfig::preset("default").teb);  // dt_ref 0.3, hysteresis 0.1
  // 0.7 > 2 dt_ref: split into 0.35 + 0.35 with the mid pose; 0.1 < 0.2: merged into
  // the next gap (0.3 + 0.1), dropping the pose between them (x = 3).
  core.band() = band_with({0.7, 0.3, 0.1, 0.3});
  core.resize();
  const Band& b = core.band();
  ASSERT_EQ(b.dt.size(), 4u);
  EXPECT_NEAR(b.dt[0], 0.35, 1e-12);
  EXPECT_NEAR(b.dt[1], 0.35, 1e-12);
  EXPECT_NEAR(b.dt[2], 0.3, 1e-12);
  EXPECT_NEAR(b.dt[3], 0.4, 1e-12);
  ASSERT_EQ(b.poses.size(), 5u);
  const double xs[5] = {0.0, 0.5, 1.0, 2.0, 4.0};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(b.poses[static_cast<std::size_t>(k)][0], xs[k], 1e-12) << k;

  // 0.5 in (dt_ref + hysteresis, 2 dt_ref]: the surplus 0.2 moves to the next gap.
  core.band() = band_with({0.5, 0.3, 0.3});
  core.resize();
  ASSERT_EQ(core.band().dt.size(), 3u);
  EXPECT_NEAR(core.band().dt[0], 0.3, 1e-12);
  EXPECT_NEAR(core.band().dt[1], 0.3, 1e-12);  // 0.5 pushed on: 0.3 + 0.2 = 0.5, shifted again
  EXPECT_NEAR(core.band().dt[2], 0.5, 1e-12);
  double total = 0.0;
  for (double d : core.band().dt) total += d;
  EXPECT_NEAR(total, 1.1, 1e-12);  // resizing never changes the band's duration
}

PlanningProblem problem(const TerrainMap& map, double gx, double gy) {
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {0.0, 0.0, 0.0};
  pb.goal_x = gx;
  pb.goal_y = gy;
  return pb;
}

TEST(TebPlanner, FlatGroundStraightTimeOptimalBand) {
  const TerrainMap map = forest_map(-4, -4, 12, {});
  TebPlanner teb;
  const PlanResult r = teb.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const auto& t = r.trajectory;
  EXPECT_NEAR(t.poses.back().x, 6.0, 1e-9);
  double max_dev = 0.0;
  for (const auto& p : t.poses) max_dev = std::max(max_dev, std::abs(p.y));
  EXPECT_LT(max_dev, 0.02);
  double v, w;
  max_rates(t, &v, &w);
  // TEB's soft bounds at its own weights (velocity 2) let the optimum overshoot
  // v_max a little; never by more than 10 %.
  EXPECT_LT(v, 0.8 * 1.1);
  EXPECT_GT(v, 0.6);  // time-optimal: cruises near v_max - epsilon
  // From rest to rest at a_max 0.5, v_max 0.8 over 6 m: 6/0.8 + 0.8/0.5 = 9.1 s; the
  // soft limits may shave up to 10 % off.
  EXPECT_GT(t.duration(), 9.1 * 0.9);
  EXPECT_LT(t.duration(), 11.5);
  // Resized: every gap near dt_ref within the hysteresis (the last may hold the rest).
  for (std::size_t k = 0; k + 1 < t.dt.size(); ++k) EXPECT_LT(t.dt[k], 0.6 + 1e-9);
}

TEST(TebPlanner, PushedAwayFromScatteredTrees) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  TebPlanner teb;
  const PlanResult r = teb.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  // The straight line passes 0.1 m from the tree centre at (2, 0.1), i.e. through
  // its trunk samples. A single band (no homotopy-class exploration) started on that
  // line is pushed off it by the growing obstacle weight, but at TEB's 4 x 5
  // iterations not out to min_obstacle_dist (0.5 m): measured 0.22 m.
  TimedTrajectory line;
  line.poses = {{0, 0, 0}, {6, 0, 0}};
  line.dt = {1.0};
  EXPECT_LT(min_clearance(map, line), 0.01);
  EXPECT_GT(min_clearance(map, r.trajectory), 0.15);
  EXPECT_NEAR(r.trajectory.poses.back().x, 6.0, 1e-9);
}

TEST(TebPlanner, KeepsClearOfTreesBesideTheLine) {
  // Trees 0.45-0.6 m off the line: inside min_obstacle_dist + epsilon, so the
  // obstacle hinge is active and must win against time optimality.
  const TerrainMap map = forest_map(-4, -4, 12, {{2.0, 0.45, 0.2}, {4.0, -0.5, 0.2}, {3.0, 2.0, 0.2}});
  TebPlanner teb;
  const PlanResult r = teb.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_GT(min_clearance(map, r.trajectory), 0.4);
}

TEST(TebPlanner, WithAGlobalPathTheBandFollowsItAndEndsOnIt) {
  const TerrainMap map = forest_map(-4, -4, 12, {});
  // A detour through (3, 1.5).
  GlobalPath gp;
  for (int i = 0; i <= 60; ++i) {
    const double x = 0.1 * i;
    gp.poses.push_back({x, 1.5 * std::sin(M_PI * x / 6.0), 0.0});
  }
  gp.spacing = 0.1;
  PlanningProblem pb = problem(map, 6.0, 0.0);
  TebPlanner plain;
  const PlanResult a = plain.plan(pb);
  pb.global_path = &gp;
  TebPlanner along;
  const PlanResult b = along.plan(pb);
  ASSERT_EQ(a.status, PlanStatus::kOk);
  ASSERT_EQ(b.status, PlanStatus::kOk);
  double ya = 0.0, yb = 0.0;
  for (const auto& p : a.trajectory.poses) ya = std::max(ya, p.y);
  for (const auto& p : b.trajectory.poses) yb = std::max(yb, p.y);
  EXPECT_LT(ya, 0.02);
  // The local goal is the path's point 3 m of arc ahead, held with the path's heading;
  // the band, initialised along the path, ends there.
  const Pose2& g = along.local_goal();
  double arc = 0.0;
  std::size_t k = 0;
  while (k + 1 < gp.poses.size() &&
         arc + std::hypot(gp.poses[k + 1].x - gp.poses[k].x, gp.poses[k + 1].y - gp.poses[k].y) < 3.0) {
    arc += std::hypot(gp.poses[k + 1].x - gp.poses[k].x, gp.poses[k + 1].y - gp.poses[k].y);
    ++k;
  }
  EXPECT_GT(g.x, gp.poses[k].x - 1e-9);
  EXPECT_LT(g.x, gp.poses[k + 1].x + 1e-9);
  EXPECT_NEAR(g.y, 1.5 * std::sin(M_PI * g.x / 6.0), 0.01);
  EXPECT_NEAR(b.trajectory.poses.back().x, g.x, 1e-9);
  EXPECT_NEAR(b.trajectory.poses.back().yaw, g.yaw, 1e-9);
  EXPECT_GT(yb, 1.3);
  // Line mode with via points every 0.5 m (the CAP authors' setting): the band starts
  // on the chord to the clamped goal, and the via weight 1 against time and
  // kinematics (1 and 1000) pulls it only part of the way (measured 0.51 m of the
  // 1.5 m detour, with BandLm) -- the previous default.
  TebPlannerConfig line;
  line.set("local_goal", "line");
  line.set("via_spacing", "0.5");
  TebPlanner via(line);
  const PlanResult c = via.plan(pb);
  ASSERT_EQ(c.status, PlanStatus::kOk);
  double yc = 0.0;
  for (const auto& p : c.trajectory.poses) yc = std::max(yc, p.y);
  EXPECT_GT(yc, ya + 0.04);
  EXPECT_LT(yc, 1.0);
}

TEST(TebPlanner, WarmStartPrunesPosesBehindTheRobot) {
  const TerrainMap map = forest_map(-4, -4, 12, {});
  TebPlanner teb;
  PlanningProblem pb = problem(map, 6.0, 0.0);
  const PlanResult r1 = teb.plan(pb);
  ASSERT_EQ(r1.status, PlanStatus::kOk);
  pb.state.pose = {1.0, 0.0, 0.0};
  pb.state.v = 0.5;
  pb.state.t = 2.0;
  const PlanResult r2 = teb.plan(pb);
  ASSERT_EQ(r2.status, PlanStatus::kOk);
  EXPECT_NEAR(r2.trajectory.poses.front().x, 1.0, 1e-12);
  EXPECT_LT(r2.trajectory.poses.size(), r1.trajectory.poses.size());
  for (const auto& p : r2.trajectory.poses) EXPECT_GT(p.x, 1.0 - 1e-9);
}

TEST(TebPlanner, ScoutPresetLimits) {
  const TerrainMap map = forest_map(-4, -4, 12, {});
  TebPlanner teb(TebPlannerConfig::preset("scout"));
  PlanningProblem pb = problem(map, 4.0, 2.0);
  const PlanResult r = teb.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_EQ(teb.config().teb.v_max, 0.6);
  EXPECT_EQ(teb.config().teb.omega_max, 0.2);
  EXPECT_EQ(teb.config().teb.a_max, 0.25);
  EXPECT_DOUBLE_EQ(teb.config().teb.min_obstacle_dist, 0.65);
  // weight_optimaltime 80 against TEB's velocity weight 2: the soft limits give way and
  // the band is faster than the default's (measured max 1.75 m/s on this query); the
  // common tracker clamps what the robot actually drives.
  TebPlanner plain;
  const PlanResult d = plain.plan(pb);
  ASSERT_EQ(d.status, PlanStatus::kOk);
  EXPECT_LT(r.trajectory.duration(), d.trajectory.duration());
  EXPECT_EQ(teb.config().teb.w_time, 80.0);
  EXPECT_EQ(teb.config().teb.w_obstacle, 100.0);
}

TEST(TebPlanner, GoalBeyondTheMapIsClampedAndDeterministic) {
  const TerrainMap map = forest_map(-4, -4, 8, testing::scattered_trees());
  TebPlanner a, b;
  const PlanResult ra = a.plan(problem(map, 20.0, 0.0));
  const PlanResult rb = b.plan(problem(map, 20.0, 0.0));
  ASSERT_EQ(ra.status, PlanStatus::kOk);
  EXPECT_NEAR(ra.trajectory.poses.back().x, 4.0 - 0.3, 1e-9);
  ASSERT_EQ(ra.trajectory.poses.size(), rb.trajectory.poses.size());
  for (std::size_t k = 0; k < ra.trajectory.poses.size(); ++k) {
    EXPECT_EQ(ra.trajectory.poses[k].x, rb.trajectory.poses[k].x);
    EXPECT_EQ(ra.trajectory.poses[k].y, rb.trajectory.poses[k].y);
  }
}

// Target only, TEB's straight band to the clamped goal on the same moving map as the
// PUTN-like and Uneven-like tests, whose first clamped goal lies inside a tree. With
// the default (the goal kept, as CAP keeps it) the band threads that trunk; with
// teb.goal_search_m it ends beside it and the robot passes clear of every tree.
TEST(TebPlanner, TargetOnlyFlatWorldWithScatteredTreesReachesTheGoalOnAMovingMap) {
  const Heightfield world = testing::flat_forest(16.0, testing::trees_on_the_clamp_point());
  const TerrainMap whole(world);
  const auto clearance = [&](const testing::MovingRun& run) {
    TimedTrajectory t;
    t.poses = run.visited;
    t.dt.assign(run.visited.size() - 1, 0.1);
    return min_clearance(whole, t);
  };
  // capbench's earlier TEB (the single nearest obstacle sample, no inflation term, one
  // band, no feasibility check) keeps the goal where the line leaves the map, on a
  // trunk, and threads it.
  TebPlannerConfig old_form;
  old_form.teb.obstacle_association = TebObstacleAssociation::kNearest;
  old_form.teb.w_inflation = 0.0;
  old_form.teb.feasibility_check_poses = 0;
  old_form.homotopy.classes = 1;
  TebPlanner kept(old_form);
  const auto threaded = testing::roll_out_moving(kept, world, {1.0, 8.0, 0.0}, 15.0, 8.0, 400);
  EXPECT_LT(clearance(threaded), 0.2);
  // teb_local_planner's association and inflation keep the band off the trunk.
  TebPlanner faithful;
  const auto kept_clear = testing::roll_out_moving(faithful, world, {1.0, 8.0, 0.0}, 15.0, 8.0, 400);
  EXPECT_GT(clearance(kept_clear), 0.3);
  TebPlannerConfig cfg;
  cfg.goal_search_m = 2.0;
  TebPlanner moved(cfg);
  const auto run = testing::roll_out_moving(moved, world, {1.0, 8.0, 0.0}, 15.0, 8.0, 400);
  EXPECT_EQ(run.failures, 0);
  EXPECT_TRUE(run.reached) << "ended at " << run.visited.back().x << ", " << run.visited.back().y;
  EXPECT_GT(clearance(run), 0.3);
}

TEST(TebPlanner, ConfigErrorsNameTheField) {
  TebPlannerConfig c;
  try {
    c.set("dt_ref", "-0.1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "teb.dt_ref");
  }
  EXPECT_THROW(c.set("nope", "1"), InputError);
  EXPECT_THROW(c.set("v_max", "fast"), InputError);
  EXPECT_THROW(TebPlannerConfig::preset("car"), InputError);
  c.set("w_obstacle", "70");
  EXPECT_EQ(c.teb.w_obstacle, 70.0);
  PlanningProblem pb;
  TebPlanner teb;
  EXPECT_EQ(teb.plan(pb).status, PlanStatus::kInfeasibleStart);
}

TEST(TebPlanner, SettingsDeclareEveryFieldAndRoundTrip) {
  TebPlannerConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  const std::size_t teb_keys = settings::keys(settings::of(c.teb), "").size();
  EXPECT_EQ(keys.size(), 1u + teb_keys + 4u + settings::keys(settings::of(c.homotopy), "").size());
  EXPECT_EQ(keys.front(), "preset");  // first, so that the saved keys set in order rebuild the config
  for (const char* k : {"dt_ref", "solver", "local_goal", "lookahead_m", "goal_margin", "goal_search_m"})
    EXPECT_TRUE(testing::has_key(keys, k)) << k;
  testing::expect_unknown_key([&] { c.set("dt_reff", "0.3"); }, "teb.dt_reff");
  try {
    c.set("preset", "car");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "teb.preset");
  }
  // A preset replaces the whole config.
  c.set("w_obstacle", "70");
  c.set("preset", "scout");
  EXPECT_EQ(settings::to_json(settings::of(c)).dump(),
            settings::to_json(settings::of(TebPlannerConfig::preset("scout"))).dump());
  EXPECT_EQ(c.preset_name, "scout");
  EXPECT_EQ(c.teb.w_obstacle, 100.0);
  // The old spelling of the solver.
  c.set("band_lm", "0");
  EXPECT_EQ(c.teb.solver, TebSolver::kCeres);
  try {
    c.set("band_lm", "yes");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "teb.band_lm");
  }
  c.set("goal_search_m", "1.5");
  c.set("max_poses", "150");
  testing::expect_round_trip(c, [](TebPlannerConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  testing::expect_round_trip(TebPlannerConfig{},
                             [](TebPlannerConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  // TEB's defaults, saved as they were before the settings declarations.
  const auto j = settings::to_json(settings::of(TebPlannerConfig{}));
  EXPECT_EQ(j["preset"], "default");
  EXPECT_EQ(j["w_velocity"], 2.0);
  EXPECT_EQ(j["solver"], "band_lm");
  EXPECT_EQ(j["via_spacing"], 0.0);
  EXPECT_EQ(j["local_goal"], "path");
}

// Table I's ablation: "CAP (paper)" without its capsizing term is the TEB baseline, so
// the two rows differ by that term alone. Same band, bitwise, on a tilted plane with
// trees and a curved global path (the via points set alike: TEB's default has none,
// the CAP authors' have one every 0.5 m).
TEST(TebPlanner, CapsPaperFormWithoutTheCapsizingTermIsTeb) {
  const TerrainMap map = forest_map(-4, -4, 12, {{2.0, 0.6, 0.15}, {4.0, -0.8, 0.15}}, 0.2);
  GlobalPath gp;
  for (int i = 0; i <= 60; ++i) gp.poses.push_back({0.1 * i, 1.0 * std::sin(M_PI * 0.1 * i / 6.0), 0.0});
  gp.spacing = 0.1;
  PlanningProblem pb = problem(map, 6.0, 0.0);
  pb.global_path = &gp;
  CapConfig cc = CapConfig::preset("paper");
  cc.w_capsize = 0.0;
  cc.teb.via_spacing = 0.0;
  CapPlanner cap(RobotModel{}, cc);
  TebPlanner teb;
  for (int replan = 0; replan < 3; ++replan) {
    const PlanResult a = cap.plan(pb), b = teb.plan(pb);
    ASSERT_EQ(a.status, PlanStatus::kOk);
    ASSERT_EQ(b.status, PlanStatus::kOk);
    ASSERT_EQ(a.trajectory.poses.size(), b.trajectory.poses.size());
    for (std::size_t k = 0; k < a.trajectory.poses.size(); ++k) {
      EXPECT_EQ(a.trajectory.poses[k].x, b.trajectory.poses[k].x) << replan << " " << k;
      EXPECT_EQ(a.trajectory.poses[k].y, b.trajectory.poses[k].y) << replan << " " << k;
      EXPECT_EQ(a.trajectory.poses[k].yaw, b.trajectory.poses[k].yaw) << replan << " " << k;
    }
    EXPECT_EQ(a.trajectory.dt, b.trajectory.dt);
    pb.state.pose = a.trajectory.at_time(0.5);  // warm starts too
  }
  // With the capsizing term back the bands differ (a check that the comparison can
  // fail). The plane is tilted 0.2 rad (11.5 deg); a reserve of 0.45 rad brings the
  // contact rectangle's pitch limit, atan(0.249 / 0.35) = 35.4 deg, down to 9.6 deg, so
  // f_theta acts on the plane itself and not only beside the trunks (where TEB's
  // obstacle and inflation terms keep the band away).
  CapConfig with = CapConfig::preset("paper");
  with.teb.via_spacing = 0.0;
  with.tip_margin = 0.45;
  CapPlanner cap2(RobotModel{}, with);
  TebPlanner teb2;
  pb.state.pose = {0.0, 0.0, 0.0};
  const PlanResult c = cap2.plan(pb), d = teb2.plan(pb);
  bool differ = c.trajectory.poses.size() != d.trajectory.poses.size();
  for (std::size_t k = 0; !differ && k < c.trajectory.poses.size(); ++k)
    differ = c.trajectory.poses[k].yaw != d.trajectory.poses[k].yaw;
  EXPECT_TRUE(differ);
}

TEST(CapPreset, PaperIsEq8OnTebsWeights) {
  const CapConfig p = CapConfig::preset("paper");
  const TebPlannerConfig t;
  EXPECT_EQ(p.preset_name, "paper");
  EXPECT_EQ(p.tip_margin, 0.0);
  EXPECT_EQ(p.w_tilt_excess, 0.0);
  EXPECT_EQ(p.w_segment_rise, 0.0);
  EXPECT_EQ(p.model, "contact");
  // Every TEB setting but the via points is TEB's.
  TebConfig a = p.teb, b = t.teb;
  a.via_spacing = b.via_spacing = 0.0;
  EXPECT_EQ(settings::to_json(settings::of(a)).dump(), settings::to_json(settings::of(b)).dump());
  EXPECT_EQ(p.teb.via_spacing, 0.5);
  // capbench's CAP is the default; a preset replaces the whole config, like TEB's.
  CapConfig c;
  EXPECT_EQ(c.preset_name, "capbench");
  c.set("w_capsize", "3");
  c.set("preset", "paper");
  EXPECT_EQ(settings::to_json(settings::of(c)).dump(), settings::to_json(settings::of(p)).dump());
  try {
    c.set("preset", "fast");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "cap.preset");
  }
}

}  // namespace
}  // namespace capbench

namespace capbench {
namespace {

// TEB's feasibility check on the first poses (teb.feasibility_check_poses 5): a robot
// whose centre is 0.3 m from a trunk's samples (< feasibility_radius 0.35 m) gets no
// plan, and the bands are dropped; with the check off the same problem plans.
TEST(TebPlanner, APlanStartingAgainstATrunkIsInfeasible) {
  // A trunk of radius 0.15 m at (0.4, 0): its nearest sample is at x = 0.3.
  const TerrainMap map = forest_map(-4, -4, 12, {{0.4, 0.0, 0.15}}, 0.0);
  ASSERT_TRUE(map.is_obstacle(0.3, 0.0));
  ASSERT_FALSE(map.is_obstacle(0.2, 0.0));
  PlanningProblem pb = problem(map, 3.0, 2.0);
  TebPlanner teb;
  const PlanResult r = teb.plan(pb);
  EXPECT_EQ(r.status, PlanStatus::kNoSolution);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos) << r.message;
  EXPECT_EQ(teb.core().band().size(), 0u);
  TebPlannerConfig off;
  off.teb.feasibility_check_poses = 0;
  TebPlanner unchecked(off);
  EXPECT_EQ(unchecked.plan(pb).status, PlanStatus::kOk);
  // Away from the trunk the check passes.
  pb.state.pose = {-2.0, 0.0, 0.0};
  EXPECT_EQ(teb.plan(pb).status, PlanStatus::kOk);
}

}  // namespace
}  // namespace capbench
