#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "baseline_test_util.hpp"
#include "capbench/baselines/dubins.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/terrain_pca.hpp"
#include "capbench/worlds/error.hpp"
#include "settings_check.hpp"

using namespace capbench;
using namespace capbench::testing;

namespace {

void expect_endpoints(const GlobalPath& p, const Pose2& start, double gx, double gy, double tol = 0.3) {
  ASSERT_GE(p.poses.size(), 2u);
  EXPECT_NEAR(p.poses.front().x, start.x, 1e-9);
  EXPECT_NEAR(p.poses.front().y, start.y, 1e-9);
  EXPECT_LE(std::hypot(p.poses.back().x - gx, p.poses.back().y - gy), tol);
  for (std::size_t k = 1; k < p.poses.size(); ++k)
    EXPECT_LE(std::hypot(p.poses[k].x - p.poses[k - 1].x, p.poses[k].y - p.poses[k - 1].y), p.spacing + 1e-9);
}

}  // namespace

TEST(ReedsShepp, ForwardStraightAndArcsHaveNoReverse) {
  const ReedsSheppSamples s = reeds_shepp_samples({0, 0, 0}, {5, 0, 0}, 1.0, 0.1);
  EXPECT_NEAR(s.length_m, 5.0, 1e-9);
  EXPECT_NEAR(s.reverse_m, 0.0, 1e-12);
  ASSERT_EQ(s.poses.size(), 51u);
  for (const auto& p : s.poses) EXPECT_NEAR(p.y, 0.0, 1e-9);

  // A quarter circle to the left of radius 2: (0,0,0) -> (2,2,pi/2).
  const ReedsSheppSamples q = reeds_shepp_samples({0, 0, 0}, {2, 2, M_PI / 2}, 2.0, 0.05);
  EXPECT_NEAR(q.length_m, M_PI, 1e-6);
  EXPECT_NEAR(q.reverse_m, 0.0, 1e-9);
  for (const auto& p : q.poses) EXPECT_NEAR(std::hypot(p.x, p.y - 2.0), 2.0, 1e-6);
  // Samples lie on the curve at no more than the step apart, ends exact.
  for (std::size_t k = 1; k < q.poses.size(); ++k)
    EXPECT_LE(std::hypot(q.poses[k].x - q.poses[k - 1].x, q.poses[k].y - q.poses[k - 1].y), 0.05 + 1e-9);
  EXPECT_NEAR(q.poses.back().yaw, M_PI / 2, 1e-12);
}

TEST(ReedsShepp, GoalBehindIsReachedInReverse) {
  const ReedsSheppSamples s = reeds_shepp_samples({0, 0, 0}, {-3, 0, 0}, 1.0, 0.1);
  EXPECT_NEAR(s.length_m, 3.0, 1e-9);
  EXPECT_NEAR(s.reverse_m, 3.0, 1e-9);
}

TEST(HybridAStar, FlatEmptyWorldIsNearlyTheStraightLine) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  HybridAStar h(RobotSpec{});
  for (const Pose2 start : {Pose2{2.0, 10.0, 0.0}, Pose2{2.0, 3.0, 0.4}, Pose2{3.0, 10.0, M_PI}}) {
    const double gx = 17.0, gy = 12.5;
    const GlobalPlanResult r = h.plan(m, start, gx, gy);
    ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
    const double straight = std::hypot(gx - start.x, gy - start.y);
    EXPECT_LE(r.path.length(), 1.05 * straight) << start.yaw;
    EXPECT_GE(r.path.length(), straight - 1e-9);
    expect_endpoints(r.path, start, gx, gy, 1e-6);
    EXPECT_GT(h.last_stats().expansions, 0);
  }
}

TEST(HybridAStar, AvoidsASteepMesaAndClimbsNone) {
  // A 1.5 m mesa with 50 deg sides between start and goal: the path goes round it.
  const TerrainMap m = make_map(20.0, 0.1, [](double x, double y) { return mesa(x, y, 10, 10, 2.0, 1.5, 50.0); });
  HybridAStar h(RobotSpec{});
  const GlobalPlanResult r = h.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const GlobalPathStats st = measure_path(m, r.path, RobotSpec{});
  EXPECT_LT(st.max_slope_deg, h.config().max_slope_deg);
  EXPECT_GT(st.length_m, 16.0);
}

TEST(HybridAStar, GoalWalledOffBySteepTerrainIsNoSolutionNotAHang) {
  // The goal sits in a crater whose 55 deg rim rises 1.2 m all round.
  auto crater = [](double x, double y) {
    const double r = std::hypot(x - 14.0, y - 10.0);
    return std::clamp(1.2 - std::abs(r - 3.0) * std::tan(55.0 * M_PI / 180.0), 0.0, 1.2);
  };
  const TerrainMap m = make_map(20.0, 0.1, crater);
  HybridAStar h(RobotSpec{});
  const GlobalPlanResult r = h.plan(m, {3.0, 10.0, 0.0}, 14.0, 10.0);
  EXPECT_EQ(r.status, PlanStatus::kNoSolution);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.path.poses.empty());

  // With the expansion bound as the only stop, it still ends with no_solution. The
  // detour round the mesa is over 16 m: at 0.4 m a primitive and with the Reeds-Shepp
  // expansion reaching 6 m it takes more than 25 expansions at any heuristic weight.
  HybridAStarConfig c;
  c.max_expansions = 20;
  HybridAStar bounded(RobotSpec{}, c);
  const TerrainMap open = make_map(20.0, 0.1, [](double x, double y) { return mesa(x, y, 10, 10, 2.0, 1.5, 50.0); });
  const GlobalPlanResult b = bounded.plan(open, {2.0, 10.0, 0.0}, 18.0, 10.0);
  EXPECT_EQ(b.status, PlanStatus::kNoSolution);
  EXPECT_NE(b.message.find("max_expansions"), std::string::npos) << b.message;
  EXPECT_EQ(bounded.last_stats().expansions, 20);
}

TEST(HybridAStar, BadStartOrGoalIsInfeasibleStart) {
  const TerrainMap m = make_map(20.0, 0.1, [](double x, double y) { return mesa(x, y, 10, 10, 2.0, 1.5, 50.0); });
  HybridAStar h(RobotSpec{});
  EXPECT_EQ(h.plan(m, {-5.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kInfeasibleStart);
  EXPECT_EQ(h.plan(m, {2.0, 10.0, 0.0}, 25.0, 10.0).status, PlanStatus::kInfeasibleStart);
  const GlobalPlanResult on_face = h.plan(m, {2.0, 10.0, 0.0}, 7.6, 10.0);  // on the 50 deg side
  EXPECT_EQ(on_face.status, PlanStatus::kInfeasibleStart);
  EXPECT_NE(on_face.message.find("goal"), std::string::npos);
  EXPECT_EQ(h.plan(m, {7.6, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kInfeasibleStart);
}

TEST(HybridAStar, HillinessDefaultTaskAvoidsTheSteepFaces) {
  const LoadedWorld w("hilliness.yaml");
  const Task& t = w.world.tasks.front();
  HybridAStar h(w.robot);
  const GlobalPlanResult r = h.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  expect_endpoints(r.path, t.start, t.goal_x, t.goal_y);
  const GlobalPathStats st = measure_path(w.map, r.path, w.robot);
  RecordProperty("max_slope_deg", std::to_string(st.max_slope_deg));
  RecordProperty("length_m", std::to_string(st.length_m));
  EXPECT_LT(st.max_slope_deg, 40.0);
  EXPECT_LT(st.max_slope_deg, h.config().max_slope_deg + 1.0);
  EXPECT_EQ(st.footprint_collisions, 0u);
}

TEST(HybridAStar, ForestPathsKeepTheFootprintOffEveryTree) {
  const LoadedWorld w("forest.yaml");
  ASSERT_GT(w.map.obstacle_count(), 0u);
  HybridAStar h(w.robot);
  for (const auto& t : w.world.tasks) {
    const GlobalPlanResult r = h.plan(w.map, t.start, t.goal_x, t.goal_y);
    ASSERT_EQ(r.status, PlanStatus::kOk) << t.name << ": " << r.message;
    expect_endpoints(r.path, t.start, t.goal_x, t.goal_y);
    const GlobalPathStats st = measure_path(w.map, r.path, w.robot);
    EXPECT_EQ(st.footprint_collisions, 0u) << t.name;
    for (const auto& tree : w.world.trees)
      for (const auto& p : r.path.poses) ASSERT_GT(std::hypot(p.x - tree.x, p.y - tree.y), tree.radius + 0.3) << t.name;
  }
}

TEST(HybridAStar, ConfigOverridesAndValidation) {
  HybridAStarConfig c;
  c.set("heading_bins", "36");
  c.set("turn_in_place", "false");
  c.set("max_slope_deg", "30");
  EXPECT_EQ(c.heading_bins, 36);
  EXPECT_FALSE(c.turn_in_place);
  EXPECT_DOUBLE_EQ(c.max_slope_deg, 30.0);
  EXPECT_THROW(c.set("heading_bin", "36"), InputError);
  EXPECT_THROW(c.set("step_m", "x"), InputError);
  c.max_slope_deg = 95;
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "hybrid_astar.max_slope_deg");
    EXPECT_NE(std::string(e.what()).find("95"), std::string::npos);
  }
  c.max_slope_deg = 30;
  c.step_m = 0.1;  // not beyond xy_resolution_m
  try {
    c.validate("uneven.front");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "uneven.front.step_m");
    EXPECT_NE(e.rule().find("xy_resolution_m"), std::string::npos) << e.rule();
  }
}

TEST(HybridAStar, SettingsDeclareEveryFieldAndRoundTrip) {
  HybridAStarConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  EXPECT_EQ(keys.size(), 43u);
  EXPECT_EQ(keys.front(), "preset");  // first, so that the saved keys set in order rebuild the config
  for (const char* k : {"analytic_heading_offsets_deg", "turn_in_place", "analytic_allow_reverse", "collision_step_m",
                        "heuristic_weight", "path_spacing_m", "arc_cost_factor", "roughness_ref_m", "terrain_block",
                        "block_cos_xi_min", "block_sigma_max", "block_headings", "w_sigma_step", "heuristic",
                        "pca_length_m", "sigma_form", "analytic_curve"})
    EXPECT_TRUE(has_key(keys, k)) << k;
  expect_unknown_key([&] { c.set("heading_bin", "36"); }, "hybrid_astar.heading_bin");
  // The list of heading offsets, with or without brackets.
  c.set("analytic_heading_offsets_deg", "0, 45, -45");
  EXPECT_EQ(c.analytic_heading_offsets_deg, (std::vector<double>{0.0, 45.0, -45.0}));
  c.set("analytic_heading_offsets_deg", "[0,200]");
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "hybrid_astar.analytic_heading_offsets_deg");
  }
  c.set("analytic_heading_offsets_deg", "[0, 20]");
  c.set("analytic_allow_reverse", "true");
  c.set("heuristic_weight", "2.5");
  c.set("max_expansions", "1234");
  EXPECT_NO_THROW(c.validate());
  expect_round_trip(c, [](HybridAStarConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  u.set("block_headings", "12");
  u.set("sigma_form", "rms");
  expect_round_trip(u, [](HybridAStarConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  c.set("heading_bins", "2");
  EXPECT_NO_THROW(c.validate());
  c.set("heading_bins", "1");
  EXPECT_THROW(c.validate(), InputError);
  c.set("heading_bins", "72");
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
           {"terrain_block", "steep"}, {"heuristic", "manhattan"}, {"sigma_form", "m"}})
    EXPECT_THROW(c.set(key, value), InputError) << key;
  c.set("block_cos_xi_min", "1.2");
  EXPECT_THROW(c.validate(), InputError);
  c.set("block_cos_xi_min", "0.8");
  // The global source records the same resolved config.
  const auto j = global_source_config("hybrid_astar", RobotSpec{}, {{"heuristic_weight", "2.5"}, {"turn_in_place", "0"}});
  HybridAStarConfig want;
  want.heuristic_weight = 2.5;
  want.turn_in_place = false;
  EXPECT_EQ(j.dump(), settings::to_json(settings::of(want)).dump());
  EXPECT_EQ(global_source_config("none", RobotSpec{}), nlohmann::ordered_json::object());
  EXPECT_THROW(global_source_config("dijkstra", RobotSpec{}), InputError);
  EXPECT_THROW(global_source_config("hybrid_astar", RobotSpec{}, {{"step_m", "0.1"}}), InputError);
}

// ---- the "uneven" preset: Uneven-Planner's front end (kino_astar) -------------------

TEST(HybridAStar, UnevenPresetHoldsTheOriginalsValues) {
  const HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  EXPECT_EQ(u.preset_name, "uneven");
  EXPECT_EQ(u.heading_bins, 2);  // yaw_resolution 3.15 rad
  EXPECT_DOUBLE_EQ(u.xy_resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(u.step_m, 0.15);
  EXPECT_NEAR(u.min_turn_radius_m, 0.4759, 1e-4);  // 0.26 / tan(0.5)
  EXPECT_FALSE(u.turn_in_place);
  EXPECT_EQ(u.terrain_block, TerrainBlock::kPca);
  EXPECT_DOUBLE_EQ(u.block_cos_xi_min, 0.8);
  EXPECT_DOUBLE_EQ(u.block_sigma_max, 0.05);
  EXPECT_EQ(u.pca.sigma_form, SigmaForm::kRatio);
  EXPECT_DOUBLE_EQ(u.w_sigma_step, 10.0);
  EXPECT_DOUBLE_EQ(u.w_slope, 0.0);
  EXPECT_DOUBLE_EQ(u.w_roughness, 0.0);
  EXPECT_EQ(u.heuristic, HeuristicForm::kEuclidean);
  EXPECT_DOUBLE_EQ(u.heuristic_weight, 1.0001);
  EXPECT_DOUBLE_EQ(u.analytic_distance_m, 1.0);
  EXPECT_EQ(u.analytic_interval, 1);
  EXPECT_DOUBLE_EQ(u.collision_step_m, 0.06);
  EXPECT_NO_THROW(u.validate());
  // The default preset is capbench's own search, unchanged.
  const HybridAStarConfig c;
  EXPECT_EQ(c.preset_name, "capbench");
  EXPECT_EQ(c.heading_bins, 72);
  EXPECT_EQ(c.terrain_block, TerrainBlock::kSlope);
  EXPECT_EQ(c.heuristic, HeuristicForm::kGrid);
  EXPECT_DOUBLE_EQ(c.heuristic_weight, 3.0);
  EXPECT_DOUBLE_EQ(c.w_sigma_step, 0.0);
  EXPECT_EQ(settings::to_json(settings::of(HybridAStarConfig::preset("capbench"))).dump(),
            settings::to_json(settings::of(c)).dump());
  // set("preset") replaces the config; the keys after it still apply.
  HybridAStarConfig s;
  s.set("step_m", "0.5");
  s.set("preset", "uneven");
  EXPECT_DOUBLE_EQ(s.step_m, 0.15);
  s.set("block_headings", "8");
  EXPECT_EQ(s.block_headings, 8);
  try {
    s.set("preset", "kino");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "hybrid_astar.preset");
  }
  const auto j = global_source_config("hybrid_astar", RobotSpec{}, {{"preset", "uneven"}});
  EXPECT_EQ(j.dump(), settings::to_json(settings::of(u)).dump());
  EXPECT_EQ(j["preset"], "uneven");
}

// Uneven-Planner blocks a cell by the tilt of its PCA footprint, cos(xi) >= 0.8
// (xi <= 36.87 deg), where capbench blocks by a plane-fit slope of 35 deg.
TEST(HybridAStar, UnevenPresetBlocksByTheTiltBoundNotBySlope) {
  const HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  for (const auto& [deg, uneven_ok] : std::vector<std::pair<double, bool>>{{36.0, true}, {37.5, false}}) {
    const double t = std::tan(deg * M_PI / 180.0);
    const TerrainMap m = make_map(12.0, 0.1, [&](double x, double) { return t * x; });
    HybridAStar capbench(RobotSpec{}), uneven(RobotSpec{}, u);
    EXPECT_EQ(capbench.plan(m, {4.0, 6.0, M_PI / 2}, 4.0, 8.0).status, PlanStatus::kInfeasibleStart) << deg;
    const GlobalPlanResult r = uneven.plan(m, {4.0, 6.0, M_PI / 2}, 4.0, 8.0);
    EXPECT_EQ(r.status, uneven_ok ? PlanStatus::kOk : PlanStatus::kInfeasibleStart) << deg << ": " << r.message;
  }
}

// The original tests the start at its own heading and every other state at every
// heading (a cell is blocked when any heading's footprint fails). Beside a 0.8 m bank
// at 65 deg (not steep enough to be an obstacle), 0.36 m from its foot, the footprint
// along the bank (0.35 m to each side) sees flat ground; across it (0.465 m ahead) and
// diagonally (its corners, 0.58 m out) it reaches up the bank.
TEST(HybridAStar, UnevenPresetTestsTheStartAtItsHeadingAndOtherStatesAtAnyHeading) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double y) { return 0.8 * std::clamp((y - 10.0) / 0.373, 0.0, 1.0); });
  const HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  // The premise, on the PCA itself.
  EXPECT_LT(terrain_pca(m, {5.0, 9.64, 0.0}, u.pca).sigma, 1e-9);
  const TerrainSe3 across = terrain_pca(m, {5.0, 9.64, M_PI / 2}, u.pca);
  EXPECT_TRUE(across.sigma > 0.05 || across.cos_xi() < 0.8) << across.sigma;
  EXPECT_EQ(m.obstacle_count(), 0u);
  HybridAStar h(RobotSpec{}, u);
  // Along the step the start passes, but every state a primitive reaches is as close to
  // the step, blocked by the heading across it: nothing to expand.
  const GlobalPlanResult along = h.plan(m, {5.0, 9.64, 0.0}, 15.0, 8.0);
  EXPECT_EQ(along.status, PlanStatus::kNoSolution) << along.message;
  EXPECT_EQ(h.last_stats().expansions, 1);
  // Across the step the start itself fails.
  const GlobalPlanResult facing = h.plan(m, {5.0, 9.64, M_PI / 2}, 15.0, 8.0);
  EXPECT_EQ(facing.status, PlanStatus::kInfeasibleStart);
  EXPECT_NE(facing.message.find("start"), std::string::npos) << facing.message;
  // A goal that close to the step is blocked (any heading), one 1.2 m off it is not.
  EXPECT_EQ(h.plan(m, {5.0, 8.0, 0.0}, 15.0, 9.64).status, PlanStatus::kInfeasibleStart);
  const GlobalPlanResult ok = h.plan(m, {5.0, 8.8, 0.0}, 15.0, 8.0);
  ASSERT_EQ(ok.status, PlanStatus::kOk) << ok.message;
  for (const auto& p : ok.path.poses) EXPECT_LT(p.y, 9.6) << p.x;  // never where the start "along" was
}

// The analytic shot is tried at every node within 1 m of the goal (oneshot_range),
// capbench's every 4th within 6 m.
TEST(HybridAStar, UnevenPresetShootsOnlyWithinOneMetre) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  HybridAStar u(RobotSpec{}, HybridAStarConfig::preset("uneven")), c(RobotSpec{});
  ASSERT_EQ(u.plan(m, {5.0, 10.0, 0.0}, 5.9, 10.0).status, PlanStatus::kOk);
  EXPECT_EQ(u.last_stats().expansions, 1);
  EXPECT_TRUE(u.last_stats().analytic);
  const GlobalPlanResult r = u.plan(m, {5.0, 10.0, 0.0}, 6.3, 10.0);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_GT(u.last_stats().expansions, 1);
  EXPECT_TRUE(u.last_stats().analytic);
  expect_endpoints(r.path, {5.0, 10.0, 0.0}, 6.3, 10.0, 1e-6);
  ASSERT_EQ(c.plan(m, {5.0, 10.0, 0.0}, 6.3, 10.0).status, PlanStatus::kOk);
  EXPECT_EQ(c.last_stats().expansions, 1);
}

// Uneven-Planner's only terrain cost is 10 sigma per primitive (weight_sigma): a bumpy
// patch below the roughness block on the straight line is driven round, and straight
// through without that cost.
TEST(HybridAStar, UnevenPresetDrivesRoundRoughGroundItMayCross) {
  const auto bumps = [](double x, double y) {
    if (std::abs(x - 10.0) > 1.5 || std::abs(y - 10.0) > 1.5) return 0.0;
    return 0.06 * std::sin(2.0 * M_PI * x / 0.5) * std::sin(2.0 * M_PI * y / 0.5);
  };
  const TerrainMap m = make_map(20.0, 0.1, bumps);
  HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  double max_sigma = 0.0;
  for (double x = 8.0; x <= 12.0; x += 0.1)
    for (double y = 8.0; y <= 12.0; y += 0.1)
      for (double yaw : {0.0, 0.8, 1.6, 2.4}) max_sigma = std::max(max_sigma, terrain_pca(m, {x, y, yaw}, u.pca).sigma);
  EXPECT_GT(max_sigma, 0.01);
  EXPECT_LT(max_sigma, u.block_sigma_max);  // rough, yet not blocked
  const auto max_offset = [&](const HybridAStarConfig& cfg) {
    HybridAStar h(RobotSpec{}, cfg);
    const GlobalPlanResult r = h.plan(m, {3.0, 10.0, 0.0}, 17.0, 10.0);
    EXPECT_EQ(r.status, PlanStatus::kOk) << r.message;
    double off = 0.0;
    for (const auto& p : r.path.poses) off = std::max(off, std::abs(p.y - 10.0));
    return off;
  };
  EXPECT_GT(max_offset(u), 1.5);
  u.w_sigma_step = 0.0;
  EXPECT_LT(max_offset(u), 0.3);
}


// analytic_curve = dubins: a goal 0.6 m behind the start is shot at once along a forward
// Dubins loop (every pose on arcs of min_turn_radius_m), where the shortest Reeds-Shepp
// curve reverses and is rejected, so the search has to turn round first.
TEST(HybridAStar, DubinsShotReachesAGoalBehindWithoutReversing) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  HybridAStarConfig u = HybridAStarConfig::preset("uneven");
  EXPECT_EQ(u.analytic_curve, AnalyticCurve::kDubins);  // the original's shot
  EXPECT_EQ(HybridAStarConfig::preset("capbench").analytic_curve, AnalyticCurve::kReedsSheppForward);
  u.set("analytic_curve", "reeds_shepp_forward");
  HybridAStar rs(RobotSpec{}, u);
  const GlobalPlanResult a = rs.plan(m, {10.0, 10.0, 0.0}, 9.4, 10.0);
  ASSERT_EQ(a.status, PlanStatus::kOk) << a.message;
  EXPECT_GT(rs.last_stats().expansions, 1);
  u.set("analytic_curve", "dubins");
  u.validate();
  EXPECT_EQ(u.analytic_curve, AnalyticCurve::kDubins);
  HybridAStar du(RobotSpec{}, u);
  const GlobalPlanResult b = du.plan(m, {10.0, 10.0, 0.0}, 9.4, 10.0);
  ASSERT_EQ(b.status, PlanStatus::kOk) << b.message;
  EXPECT_EQ(du.last_stats().expansions, 1);
  EXPECT_TRUE(du.last_stats().analytic);
  expect_endpoints(b.path, {10.0, 10.0, 0.0}, 9.4, 10.0, 1e-6);
  // The same curve as dubins_shortest to the bearing (pi: the goal lies behind).
  const DubinsPath d = dubins_shortest({10.0, 10.0, 0.0}, {9.4, 10.0, M_PI}, u.min_turn_radius_m);
  EXPECT_NEAR(b.path.length(), d.length_m(), 0.02);
  for (const auto& p : b.path.poses) EXPECT_LE(std::hypot(p.x - 10.0, p.y - 10.0), 2.0 * u.min_turn_radius_m + 0.61);
  EXPECT_THROW(u.set("analytic_curve", "dubin"), InputError);
}
