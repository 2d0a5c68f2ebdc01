#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "baseline_test_util.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"
#include "settings_check.hpp"

using namespace capbench;
using namespace capbench::testing;

namespace {

PfRrtConfig capbench_preset() { return PfRrtConfig::preset("capbench"); }

bool same_path(const GlobalPath& a, const GlobalPath& b) {
  if (a.poses.size() != b.poses.size()) return false;
  for (std::size_t k = 0; k < a.poses.size(); ++k)
    if (a.poses[k].x != b.poses[k].x || a.poses[k].y != b.poses[k].y || a.poses[k].yaw != b.poses[k].yaw) return false;
  return true;
}

}  // namespace

TEST(PfRrt, HillinessDefaultTaskReachesTheHillTop) {
  const LoadedWorld w("hilliness.yaml");
  const Task& t = w.world.tasks.front();
  PfRrtStar p(w.robot, {}, 1);
  const GlobalPlanResult r = p.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_NEAR(r.path.poses.back().x, t.goal_x, 1e-9);
  EXPECT_NEAR(r.path.poses.back().y, t.goal_y, 1e-9);
  EXPECT_GT(p.last_stats().cost, r.path.length());  // every edge costs at least 1.2 x its length
}

// capbench's earlier form (slope weight 1/35 per degree) goes round the > 40 deg faces.
TEST(PfRrt, HillinessDefaultTaskAvoidsTheSteepFacesWithTheCapbenchPreset) {
  const LoadedWorld w("hilliness.yaml");
  const Task& t = w.world.tasks.front();
  PfRrtStar p(w.robot, capbench_preset(), 1);
  const GlobalPlanResult r = p.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  ASSERT_GE(r.path.poses.size(), 2u);
  EXPECT_NEAR(r.path.poses.front().x, t.start.x, 1e-9);
  EXPECT_NEAR(r.path.poses.back().x, t.goal_x, 1e-9);
  EXPECT_NEAR(r.path.poses.back().y, t.goal_y, 1e-9);
  const GlobalPathStats st = measure_path(w.map, r.path, w.robot);
  RecordProperty("max_slope_deg", std::to_string(st.max_slope_deg));
  EXPECT_LT(st.max_slope_deg, 40.0);
  EXPECT_GT(p.last_stats().first_solution_iteration, 0);
  EXPECT_GT(p.last_stats().cost, r.path.length());  // every edge costs at least 1.2 x its length
}

// The faces are avoided by cost, not by a seed's luck: other seeds also go round them,
// along different paths of similar PUTN cost (seeds 1-5 measured 33.7-35.5).
TEST(PfRrt, HillinessOtherSeedsAlsoAvoidTheFacesAtSimilarCostWithTheCapbenchPreset) {
  const LoadedWorld w("hilliness.yaml");
  const Task& t = w.world.tasks.front();
  PfRrtStar ref(w.robot, capbench_preset(), 1);
  const GlobalPlanResult r1 = ref.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(r1.status, PlanStatus::kOk) << r1.message;
  for (std::uint64_t seed : {2u, 4u}) {
    PfRrtStar p(w.robot, capbench_preset(), seed);
    const GlobalPlanResult r = p.plan(w.map, t.start, t.goal_x, t.goal_y);
    ASSERT_EQ(r.status, PlanStatus::kOk) << seed << ": " << r.message;
    EXPECT_FALSE(same_path(r.path, r1.path)) << seed;
    EXPECT_LT(measure_path(w.map, r.path, w.robot).max_slope_deg, 40.0) << seed;
    EXPECT_NEAR(p.last_stats().cost / ref.last_stats().cost, 1.0, 0.1) << seed;
  }
}

// With PUTN's weights every slope over 10 deg saturates tau, so a hill flank costs the
// same as a > 40 deg face and the shortest crossing of the steep ground wins: PF-RRT*
// goes up a face (the cost counts tau = 1 nodes, about 1000 per metre each).
TEST(PfRrt, HillinessPutnWeightsCrossAFace) {
  const LoadedWorld w("hilliness.yaml");
  const Task& t = w.world.tasks.front();
  PfRrtStar p(w.robot, {}, 1);
  const GlobalPlanResult r = p.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_GT(measure_path(w.map, r.path, w.robot).max_slope_deg, 40.0);
  EXPECT_GT(p.last_stats().cost, 1000.0);
}

// Both edge checks keep the body's footprint off the trees; the disc keeps the centre
// line the robot's circumradius (plus margin) away, the body lattice only its half-width.
TEST(PfRrt, ForestPathsKeepTheFootprintOffEveryTree) {
  const LoadedWorld w("forest.yaml");
  for (const PfRrtConfig& cfg : {PfRrtConfig{}, capbench_preset()}) {
    PfRrtStar p(w.robot, cfg, 5);
    const bool disc = cfg.edge_check == PfRrtEdgeCheck::kDisc;
    for (const auto& t : w.world.tasks) {
      const GlobalPlanResult r = p.plan(w.map, t.start, t.goal_x, t.goal_y);
      ASSERT_EQ(r.status, PlanStatus::kOk) << cfg.preset_name << " " << t.name << ": " << r.message;
      const GlobalPathStats st = measure_path(w.map, r.path, w.robot);
      EXPECT_EQ(st.footprint_collisions, 0u) << cfg.preset_name << " " << t.name;
      EXPECT_GT(st.min_clearance_m, disc ? p.robot_radius() : p.body().half_width_m) << cfg.preset_name << " " << t.name;
    }
  }
}

TEST(PfRrt, SameSeedSamePathDifferentSeedDifferentPathOfSimilarCost) {
  const LoadedWorld w("forest.yaml");
  const Task& t = w.world.tasks.front();
  PfRrtStar a(w.robot, {}, 42), b(w.robot, {}, 42), c(w.robot, {}, 43);
  const GlobalPlanResult ra = a.plan(w.map, t.start, t.goal_x, t.goal_y);
  const GlobalPlanResult rb = b.plan(w.map, t.start, t.goal_x, t.goal_y);
  const GlobalPlanResult ra2 = a.plan(w.map, t.start, t.goal_x, t.goal_y);  // same instance again
  const GlobalPlanResult rc = c.plan(w.map, t.start, t.goal_x, t.goal_y);
  ASSERT_EQ(ra.status, PlanStatus::kOk);
  ASSERT_EQ(rc.status, PlanStatus::kOk);
  EXPECT_TRUE(same_path(ra.path, rb.path));
  EXPECT_TRUE(same_path(ra.path, ra2.path));
  EXPECT_FALSE(same_path(ra.path, rc.path));
  EXPECT_NEAR(c.last_stats().cost / b.last_stats().cost, 1.0, 0.25)
      << b.last_stats().cost << " vs " << c.last_stats().cost;
}

TEST(PfRrt, BadStartOrGoalIsInfeasibleStart) {
  const LoadedWorld w("forest.yaml");
  const Tree& tree = w.world.trees.front();
  PfRrtStar p(w.robot);
  const Task& t = w.world.tasks.front();
  const GlobalPlanResult in_tree = p.plan(w.map, {tree.x, tree.y, 0.0}, t.goal_x, t.goal_y);
  EXPECT_EQ(in_tree.status, PlanStatus::kInfeasibleStart);
  EXPECT_NE(in_tree.message.find("start"), std::string::npos);
  const GlobalPlanResult goal_tree = p.plan(w.map, t.start, tree.x, tree.y);
  EXPECT_EQ(goal_tree.status, PlanStatus::kInfeasibleStart);
  EXPECT_NE(goal_tree.message.find("goal"), std::string::npos);
  EXPECT_EQ(p.plan(w.map, t.start, 500.0, 3.0).status, PlanStatus::kInfeasibleStart);
}

TEST(PfRrt, TinyBudgetIsNoSolution) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  PfRrtConfig c;
  c.iterations = 5;
  PfRrtStar p(RobotSpec{}, c, 1);
  const GlobalPlanResult r = p.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0);
  EXPECT_EQ(r.status, PlanStatus::kNoSolution);
  EXPECT_EQ(p.last_stats().iterations, 5u);
}

TEST(GlobalSources, FactoryNamesAndErrors) {
  const RobotSpec robot;
  EXPECT_EQ(make_global_path_source("none", robot, 1), nullptr);
  EXPECT_EQ(make_global_path_source("hybrid_astar", robot, 1)->name(), "hybrid_astar");
  EXPECT_EQ(make_global_path_source("pf_rrt", robot, 1, {{"iterations", "100"}})->name(), "pf_rrt");
  try {
    make_global_path_source("rrt_connect", robot, 1);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<cli>");
    EXPECT_EQ(e.field(), "--global");
  }
  try {
    make_global_path_source("pf_rrt", robot, 1, {{"steer_m", "-1"}});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.steer_m");
  }
  expect_unknown_key([&] { make_global_path_source("pf_rrt", robot, 1, {{"traversability.w_slope", "1"}}); },
                     "pf_rrt.traversability.w_slope");
  expect_unknown_key([&] { make_global_path_source("hybrid_astar", robot, 1, {{"nope", "1"}}); }, "hybrid_astar.nope");
  // Overrides are validated together, after the last one: their order does not matter.
  EXPECT_NO_THROW(make_global_path_source(
      "pf_rrt", robot, 1, {{"traversability.ratio_min", "0.1"}, {"traversability.ratio_max", "0.2"}}));
  EXPECT_NO_THROW(make_global_path_source("hybrid_astar", robot, 1, {{"xy_resolution_m", "0.5"}, {"step_m", "0.6"}}));
}

TEST(PfRrt, SettingsDeclareEveryFieldAndRoundTrip) {
  PfRrtConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  EXPECT_EQ(keys.size(), 24u + 11u);
  for (const char* k : {"preset", "neighbours", "neighbour_radius_m", "edge_check", "body_lattice", "body_margin_m",
                        "body_check_steps", "body_lateral_points", "body_vertical_points", "edge_length",
                        "check_resolution_m", "path_spacing_m", "grid_neighbours", "stop_at_first_solution",
                        "goal_connection", "informed", "informed_margin_m", "slice_iterations",
                        "traversability.w_sparsity", "traversability.ratio_max", "traversability.spread_test"})
    EXPECT_TRUE(has_key(keys, k)) << k;
  EXPECT_EQ(keys.front(), "preset");  // first, so that the saved keys in order rebuild a config
  expect_unknown_key([&] { c.set("steer", "1"); }, "pf_rrt.steer");
  try {
    c.set("iterations", "many");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.iterations");
  }
  // neighbours = radius answers with the grid only, and needs a radius at least the steer.
  c.set("grid_neighbours", "false");
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.grid_neighbours");
  }
  c = PfRrtConfig{};
  c.set("neighbour_radius_m", "0.3");
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.neighbour_radius_m");
    EXPECT_NE(e.rule().find("steer_m"), std::string::npos) << e.rule();
  }
  c = PfRrtConfig{};
  c.set("check_resolution_m", "0.02");
  c.set("neighbours", "k_nearest");
  c.set("grid_neighbours", "false");
  c.set("traversability.w_flatness", "500");
  c.set("iterations", "777");
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(c.traversability.w_flatness, 500.0);
  expect_round_trip(c, [](PfRrtConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
  c.traversability.ratio_min = 0.5;  // above ratio_max
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.traversability.ratio_max");
  }
  const auto j = global_source_config("pf_rrt", RobotSpec{}, {{"iterations", "100"}});
  EXPECT_EQ(j["iterations"], 100);
  EXPECT_EQ(j["traversability"]["w_total"], 1.0);
  EXPECT_EQ(j["preset"], "putn");
}

// Every departure of the capbench preset from PUTN's form is its own key, and the
// preset replaces the whole config: given after another key it still goes first.
TEST(PfRrt, PresetsSwitchEveryDeparture) {
  const PfRrtConfig putn, old = capbench_preset();
  EXPECT_EQ(putn.preset_name, "putn");
  EXPECT_DOUBLE_EQ(putn.steer_m, 0.4);
  EXPECT_EQ(putn.neighbours, PfRrtNeighbours::kRadius);
  EXPECT_DOUBLE_EQ(putn.neighbour_radius_m, 1.0);
  EXPECT_EQ(putn.edge_check, PfRrtEdgeCheck::kBody);
  EXPECT_EQ(putn.edge_length, PfRrtEdgeLength::kSurface);
  EXPECT_EQ(putn.traversability.spread_test, SpreadTest::kPutn);
  EXPECT_EQ(putn.traversability.window_rounding, WindowRounding::kTruncate);
  EXPECT_DOUBLE_EQ(putn.traversability.w_slope_per_deg, 0.1);
  EXPECT_EQ(old.preset_name, "capbench");
  EXPECT_DOUBLE_EQ(old.steer_m, 1.0);
  EXPECT_EQ(old.neighbours, PfRrtNeighbours::kKNearest);
  EXPECT_EQ(old.edge_check, PfRrtEdgeCheck::kDisc);
  EXPECT_EQ(old.edge_length, PfRrtEdgeLength::kPlane);
  EXPECT_EQ(old.traversability.spread_test, SpreadTest::kNone);
  EXPECT_EQ(old.traversability.window_rounding, WindowRounding::kRound);
  EXPECT_DOUBLE_EQ(old.traversability.w_slope_per_deg, 1.0 / 35.0);
  const auto j = global_source_config("pf_rrt", RobotSpec{}, {{"steer_m", "0.7"}, {"preset", "capbench"}});
  EXPECT_EQ(j["preset"], "capbench");
  EXPECT_EQ(j["steer_m"], 0.7);
  EXPECT_EQ(j["edge_check"], "disc");
  // PUTN's real-robot configuration (for_real_scenarios/general.yaml).
  const PfRrtConfig real = PfRrtConfig::preset("putn_real");
  EXPECT_EQ(real.steer_m, 0.3);
  EXPECT_EQ(real.traversability.fit_radius_m, 0.6);
  EXPECT_EQ(real.traversability.w_total, 0.5);
  EXPECT_EQ(real.traversability.w_flatness, 2000.0);
  EXPECT_EQ(real.traversability.w_slope_per_deg, 0.03);
  EXPECT_EQ(real.traversability.w_sparsity, 0.2);
  EXPECT_EQ(real.traversability.ratio_max, 0.1);
  EXPECT_EQ(real.edge_check, PfRrtConfig{}.edge_check);  // PUTN's rules otherwise
  try {
    make_global_path_source("pf_rrt", RobotSpec{}, 1, {{"preset", "ompl"}});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.preset");
    EXPECT_NE(e.rule().find("putn, putn_real, capbench"), std::string::npos) << e.rule();
  }
}

// PUTN steers 0.4 m but takes parents and rewires among every node within 1 m.
// On open flat ground (tau 0 everywhere) from (2, 10) to (18, 10):
//  - each iteration adds at most one node, at most steer_m from the tree, so the first
//    solution needs at least ceil((16 - 0.2) / 0.4) = 40 iterations;
//  - the path's edges are at most neighbour_radius_m long, and rewiring makes some of
//    them longer than the steer.
TEST(PfRrt, SteerAndNeighbourRadiusTakeEffect) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  const auto longest_edge = [](const std::vector<Pose2>& w) {
    double d = 0.0;
    for (std::size_t k = 1; k < w.size(); ++k) d = std::max(d, std::hypot(w[k].x - w[k - 1].x, w[k].y - w[k - 1].y));
    return d;
  };
  PfRrtConfig first;
  first.stop_at_first_solution = true;
  PfRrtStar a(RobotSpec{}, first, 1);
  ASSERT_EQ(a.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
  EXPECT_GE(a.last_stats().first_solution_iteration, 40);
  PfRrtConfig far = first;
  far.steer_m = far.neighbour_radius_m = 2.0;
  PfRrtStar b(RobotSpec{}, far, 1);
  ASSERT_EQ(b.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
  EXPECT_LT(b.last_stats().first_solution_iteration, 40);  // 8 steps of 2 m would do

  PfRrtConfig c;
  c.iterations = 3000;
  PfRrtStar p(RobotSpec{}, c, 1);
  ASSERT_EQ(p.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
  EXPECT_LE(longest_edge(p.last_stats().waypoints), 1.0 + 1e-9);
  EXPECT_GT(longest_edge(p.last_stats().waypoints), 0.4 + 0.1);
  c.neighbour_radius_m = 0.5;
  PfRrtStar q(RobotSpec{}, c, 1);
  ASSERT_EQ(q.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
  EXPECT_LE(longest_edge(q.last_stats().waypoints), 0.5 + 1e-9);
  // OMPL's k-nearest RRT* (the capbench preset's) rewires only within the steer.
  c.neighbour_radius_m = 1.0;
  c.neighbours = PfRrtNeighbours::kKNearest;
  PfRrtStar k(RobotSpec{}, c, 1);
  ASSERT_EQ(k.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
  EXPECT_LE(longest_edge(k.last_stats().waypoints), 0.4 + 1e-6);
}

// A tree beside a 35 deg side slope: the ground z = tan(35 deg) y rises towards +y, the
// edge runs along the contour y = 0 from x = 3 to x = 7, and a trunk (samples 5 m tall)
// stands downhill at x in [4.9, 5.1], y in {-0.8, -0.7}: 0.70 m from the centre line,
// more than the disc's 0.5 hypot(0.93, 0.699) + 0.1 = 0.68 m.
// A body standing on the slope leans downhill with its normal n = (0, -s, c): a lattice
// point a across (e_y = (0, c, s)) and b up the normal from the ground at y = 0 lies at
// y = a c - b s. PUTN's lattice (|a| <= 0.3, b in [0.5, 0.9]) reaches
// y = -(0.3 c + 0.9 s) = -0.762 m: into the trunk. The Scout's body box (|a| <= 0.35,
// b in [0.135, 0.348]) reaches -(0.3495 c + 0.348 s) = -0.486 m: clear.
TEST(PfRrt, BodyCheckCatchesALeaningBodyTheDiscMisses) {
  const double s = std::sin(35.0 * M_PI / 180.0), c = std::cos(35.0 * M_PI / 180.0);
  EXPECT_NEAR(0.3 * c + 0.9 * s, 0.762, 1e-3);
  EXPECT_NEAR(0.3495 * c + 0.348 * s, 0.486, 1e-3);
  const auto slope = [](bool trunk) {
    return make_map(10.0, 0.1, [trunk](double x, double y0) {
      const double y = y0 - 5.0;  // the map spans y0 in [0, 10]: centre line at y0 = 5
      const double z = std::tan(35.0 * M_PI / 180.0) * y;
      const bool in = x > 4.85 && x < 5.15 && y > -0.85 && y < -0.65;
      return trunk && in ? z + 5.0 : z;
    });
  };
  const TerrainMap bare = slope(false), tree = slope(true);
  EXPECT_NEAR(tree.clearance(5.0, 5.0), 0.7, 1e-9);
  PfRrtConfig putn_body;
  putn_body.body_lattice = PfRrtBodyLattice::kPutn;
  const PfRrtStar disc(RobotSpec{}, capbench_preset()), robot(RobotSpec{}), putn(RobotSpec{}, putn_body);
  EXPECT_NEAR(putn.body().centre_m, 0.7, 1e-12);
  for (const PfRrtStar* p : {&disc, &robot, &putn}) EXPECT_TRUE(p->edge_valid(bare, 3.0, 5.0, 7.0, 5.0));
  EXPECT_TRUE(disc.edge_valid(tree, 3.0, 5.0, 7.0, 5.0));
  EXPECT_TRUE(robot.edge_valid(tree, 3.0, 5.0, 7.0, 5.0));
  EXPECT_FALSE(putn.edge_valid(tree, 3.0, 5.0, 7.0, 5.0));
  EXPECT_FALSE(putn.edge_valid(tree, 7.0, 5.0, 3.0, 5.0));  // the same edge the other way
}

// A log across the way (a ridge 0.3 m high with 35 deg flanks, too gentle for an obstacle
// sample): the disc sees nothing; the Scout's body box, 0.135 m above the ground, sweeps
// into it; PUTN's lattice, 0.5 m up, passes over.
TEST(PfRrt, BodyCheckRejectsALogUnderTheChassis) {
  const TerrainMap m = make_map(10.0, 0.1, [](double x, double) {
    return std::max(0.0, 0.3 - std::abs(x - 5.0) * std::tan(35.0 * M_PI / 180.0));
  });
  EXPECT_EQ(m.obstacle_count(), 0u);
  PfRrtConfig putn_body;
  putn_body.body_lattice = PfRrtBodyLattice::kPutn;
  const PfRrtStar disc(RobotSpec{}, capbench_preset()), robot(RobotSpec{}), putn(RobotSpec{}, putn_body);
  EXPECT_TRUE(disc.edge_valid(m, 4.0, 5.0, 6.0, 5.0));
  EXPECT_FALSE(robot.edge_valid(m, 4.0, 5.0, 6.0, 5.0));
  EXPECT_TRUE(putn.edge_valid(m, 4.0, 5.0, 6.0, 5.0));
  EXPECT_TRUE(robot.edge_valid(m, 4.0, 3.0, 4.0, 7.0));  // beside the log, along it
}

// The other way round: a trunk 0.5 m beside the centre line on flat ground is inside the
// disc (0.68 m) but clear of the body (half-width 0.3495 m, no lean on flat ground).
TEST(PfRrt, BodyCheckPassesATrunkTheDiscRejects) {
  const TerrainMap m = make_map(10.0, 0.1, [](double x, double y) {
    return std::abs(x - 5.0) < 0.05 && std::abs(y - 5.5) < 0.05 ? 5.0 : 0.0;
  });
  EXPECT_NEAR(m.clearance(5.0, 5.0), 0.5, 1e-9);
  const PfRrtStar disc(RobotSpec{}, capbench_preset()), robot(RobotSpec{});
  EXPECT_FALSE(disc.edge_valid(m, 3.0, 5.0, 7.0, 5.0));
  EXPECT_TRUE(robot.edge_valid(m, 3.0, 5.0, 7.0, 5.0));
  EXPECT_FALSE(robot.edge_valid(m, 3.0, 5.3, 7.0, 5.3));  // 0.2 m: the body sweeps it
  PfRrtConfig wide;
  wide.body_margin_m = 0.2;  // half-width 0.5495
  EXPECT_FALSE(PfRrtStar(RobotSpec{}, wide).edge_valid(m, 3.0, 5.0, 7.0, 5.0));
}

// PUTN's edge length is between the nodes' body centres, which stand along the normals:
// on a plane of slope a, an edge up the fall line of plan length L is L / cos(a) long.
TEST(PfRrt, SurfaceEdgeLengthOnATiltedPlane) {
  const double a = 20.0 * M_PI / 180.0;
  const TerrainMap m = make_map(10.0, 0.1, [a](double x, double) { return std::tan(a) * x; });
  PfRrtConfig surface, plane;
  plane.edge_length = PfRrtEdgeLength::kPlane;
  const PfRrtBody body = pf_rrt_body(RobotSpec{}, surface);
  const PfRrtTerrain ts(m, surface, body), tp(m, plane, body);
  EXPECT_NEAR(ts.edge_length(4.0, 5.0, 5.0, 5.0), 1.0 / std::cos(a), 1e-9);
  EXPECT_NEAR(ts.edge_length(4.0, 4.0, 4.0, 5.0), 1.0, 1e-9);  // along the contour
  EXPECT_NEAR(tp.edge_length(4.0, 5.0, 5.0, 5.0), 1.0, 1e-12);
  // tau = 0.1 x 20 deg, saturated at 1: PUTN's cost factor 1 + 0.1 (2 / 0.0001).
  EXPECT_NEAR(ts.tau(4.0, 5.0), 1.0, 1e-12);
  EXPECT_NEAR(ts.edge_cost(4.0, 5.0, 5.0, 5.0), putn_edge_cost(1.0 / std::cos(a), 1.0, 1.0), 1e-6);
  EXPECT_NEAR((ts.node_centre(4.0, 5.0) - Eigen::Vector3d(4.0, 5.0, 4.0 * std::tan(a))).norm(), body.centre_m, 1e-9);
}

TEST(GlobalSources, ResampleKeepsEndsAndSpacing) {
  const GlobalPath p = resample_path({{0, 0, 0}, {1, 0, 0}, {1, 0, 1.0}, {1, 2, 0}}, 0.25);
  ASSERT_EQ(p.poses.size(), 13u);  // 3 m at 0.25 m, the spot turn dropped
  EXPECT_DOUBLE_EQ(p.poses.back().y, 2.0);
  EXPECT_NEAR(p.length(), 3.0, 1e-12);
  EXPECT_NEAR(p.poses.back().yaw, M_PI / 2, 1e-12);
}

// The range-limited grid neighbours must grow the same tree as OMPL's GNAT over all
// nodes: the same path, bit for bit, and the same cost, on the 8 x 8 m local maps the
// PUTN-like planner replans on (several seeds and start points on hilliness) and on
// the whole hilliness and forest maps.
TEST(PfRrt, GridNeighboursGiveTheSamePathsAsGnat) {
  struct Case {
    const char* world;
    double dx, dy;  // start offset from the task's start [m]
    bool local;
    std::uint64_t seed;
    int iterations;
  };
  const Case cases[] = {{"hilliness.yaml", 0.0, 0.0, true, 1, 1500},  {"hilliness.yaml", 6.0, 1.0, true, 2, 1500},
                        {"hilliness.yaml", 12.0, 2.0, true, 3, 1500}, {"forest.yaml", 0.0, 0.0, true, 4, 1500},
                        {"hilliness.yaml", 0.0, 0.0, false, 5, 4000}, {"forest.yaml", 0.0, 0.0, false, 6, 4000}};
  int solved = 0;
  for (const Case& c : cases) {
    const LoadedWorld w(c.world);
    const Task& t = w.world.tasks.front();
    Pose2 s = t.start;
    s.x += c.dx;
    s.y += c.dy;
    const TerrainMap local(w.world.mapped_heights().crop(s.x, s.y, 8.0, 8.0));
    const TerrainMap& map = c.local ? local : w.map;
    const auto& g = map.geometry();
    const double gx = c.local ? std::min(t.goal_x, g.x_max() - 0.5) : t.goal_x;
    const double gy = c.local ? std::clamp(t.goal_y, g.origin_y + 0.5, g.y_max() - 0.5) : t.goal_y;
    PfRrtConfig grid = capbench_preset(), gnat = capbench_preset();
    grid.iterations = gnat.iterations = c.iterations;
    gnat.grid_neighbours = false;
    PfRrtStar a(w.robot, grid, c.seed), b(w.robot, gnat, c.seed);
    const GlobalPlanResult ra = a.plan(map, s, gx, gy), rb = b.plan(map, s, gx, gy);
    const std::string what = std::string(c.world) + (c.local ? " local" : " global") + " seed " + std::to_string(c.seed);
    ASSERT_EQ(ra.status, rb.status) << what;
    if (ra.status != PlanStatus::kOk) continue;
    ++solved;
    EXPECT_TRUE(same_path(ra.path, rb.path)) << what;
    EXPECT_EQ(a.last_stats().cost, b.last_stats().cost) << what;
    EXPECT_EQ(a.last_stats().first_solution_iteration, b.last_stats().first_solution_iteration) << what;
  }
  EXPECT_GE(solved, 5);
}

// The robot's attitude along a path on a plane of slope a = 20 deg falling along -x:
// up the fall line pitch = a and roll = 0; along the contour the reverse; on the
// diagonal tan(pitch) = tan(a) cos 45 deg (14.43 deg) and sin(roll) = sin(a) sin 45 deg
// (13.99 deg).
TEST(GlobalSources, PathAttitudeOnATiltedPlane) {
  const double a = 20.0 * M_PI / 180.0;
  const TerrainMap m = make_map(10.0, 0.1, [a](double x, double) { return std::tan(a) * x; });
  const RobotSpec robot;
  const GlobalPath up = resample_path({{3.0, 5.0, 0.0}, {7.0, 5.0, 0.0}}, 0.1);
  const GlobalPath across = resample_path({{5.0, 3.0, 0.0}, {5.0, 7.0, 0.0}}, 0.1);
  const GlobalPath diagonal = resample_path({{3.0, 3.0, 0.0}, {6.0, 6.0, 0.0}}, 0.1);
  const PathAttitude pu = path_attitude(m, up, robot);
  EXPECT_EQ(pu.fitted_poses, up.poses.size());
  EXPECT_NEAR(pu.max_pitch_rad, a, 1e-9);
  EXPECT_NEAR(pu.max_roll_rad, 0.0, 1e-9);
  const PathAttitude pa = path_attitude(m, across, robot);
  EXPECT_NEAR(pa.max_pitch_rad, 0.0, 1e-9);
  EXPECT_NEAR(pa.max_roll_rad, a, 1e-9);
  const PathAttitude pd = path_attitude(m, diagonal, robot);
  EXPECT_NEAR(pd.max_pitch_rad, std::atan(std::tan(a) * M_SQRT1_2), 1e-9);
  EXPECT_NEAR(pd.max_roll_rad, std::asin(std::sin(a) * M_SQRT1_2), 1e-9);
  EXPECT_NEAR(pd.max_pitch_rad * 180.0 / M_PI, 14.43, 0.01);
  EXPECT_NEAR(pd.max_roll_rad * 180.0 / M_PI, 13.99, 0.01);
  // Going down the fall line pitches as much (magnitudes).
  const GlobalPath down = resample_path({{7.0, 5.0, 0.0}, {3.0, 5.0, 0.0}}, 0.1);
  EXPECT_NEAR(path_attitude(m, down, robot).max_pitch_rad, a, 1e-9);
}

// Where the contact rectangle crosses from flat ground onto the slope, the fit is of
// the rectangle, not of the ground under the centre: a step from 0 to 20 deg at x = 5.
TEST(GlobalSources, PathAttitudeFitsTheContactRectangle) {
  const double a = 20.0 * M_PI / 180.0;
  const TerrainMap m = make_map(10.0, 0.1, [a](double x, double) { return std::tan(a) * std::max(0.0, x - 5.0); });
  const RobotSpec robot;
  const PathAttitude flat = path_attitude(m, resample_path({{1.0, 5.0, 0.0}, {4.7, 5.0, 0.0}}, 0.1), robot);
  EXPECT_NEAR(flat.max_pitch_rad, 0.0, 1e-12);  // the rear half-wheelbase 0.249 m stays off the slope
  const GlobalPath p = resample_path({{1.0, 5.0, 0.0}, {9.0, 5.0, 0.0}}, 0.1);
  const PathAttitude at = path_attitude(m, p, robot);
  EXPECT_NEAR(at.max_pitch_rad, a, 1e-9);
  EXPECT_GE(p.poses[at.max_pitch_pose].x, 5.0 + 0.5 * robot.wheelbase - 0.1);  // all four wheels on the slope
}

// ---- PUTN's goal connection, finish and informed sampling --------------------------

namespace {

// Goal bias 1 on open ground: every sample is the goal, so the tree is a line of nodes
// 0.4 m apart (the steer) from the start toward the goal, one per iteration.
PfRrtConfig line_config(PfRrtGoalConnection connection, double tolerance) {
  PfRrtConfig c;
  c.goal_bias = 1.0;
  c.goal_connection = connection;
  c.goal_tolerance_m = tolerance;
  c.stop_at_first_solution = true;
  return c;
}

}  // namespace

// Flat ground (tau 0, so an edge costs its length x (1 + 0.2 / 1.0001)), start (2.2, 5),
// goal (7, 5): the nodes are at x = 2.2 + 0.4 k. PUTN's rule (3-D between body centres,
// here the 2-D distance, strictly below 1 m) first holds for k = 10, x = 6.2 (0.8 m; k = 9
// is 1.2 m away), in iteration 10; the path is finished on the goal and costs
// 4.8 x (1 + 0.2 / 1.0001) whichever nodes the rewiring skips. OMPL's 0.2 m region is
// reached in iteration 12 (x = 6.6 in 11, then the goal itself, 0.4 m away).
TEST(PfRrt, PutnGoalConnectionEndsAtTheHandComputedNode) {
  const TerrainMap m = make_map(10.0, 0.1, [](double, double) { return 0.0; });
  const double per_m = 1.0 + 0.2 / 1.0001;
  PfRrtStar p(RobotSpec{}, line_config(PfRrtGoalConnection::kPutn, 1.0), 1);
  const GlobalPlanResult r = p.plan(m, {2.2, 5.0, 0.0}, 7.0, 5.0);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const PfRrtStats& st = p.last_stats();
  EXPECT_EQ(st.first_solution_iteration, 10);
  EXPECT_EQ(st.iterations, 10u);
  ASSERT_GE(st.waypoints.size(), 3u);
  EXPECT_NEAR(st.waypoints[st.waypoints.size() - 2].x, 6.2, 1e-9);
  EXPECT_NEAR(st.waypoints[st.waypoints.size() - 2].y, 5.0, 1e-9);
  EXPECT_EQ(st.waypoints.back().x, 7.0);
  EXPECT_EQ(st.waypoints.back().y, 5.0);
  EXPECT_NEAR(st.cost, 4.8 * per_m, 1e-9);
  EXPECT_NEAR(r.path.poses.back().x, 7.0, 1e-12);

  PfRrtStar t(RobotSpec{}, line_config(PfRrtGoalConnection::kTolerance, 0.2), 1);
  ASSERT_EQ(t.plan(m, {2.2, 5.0, 0.0}, 7.0, 5.0).status, PlanStatus::kOk);
  EXPECT_EQ(t.last_stats().first_solution_iteration, 12);
  EXPECT_NEAR(t.last_stats().waypoints.back().x, 7.0, 1e-9);
  EXPECT_NEAR(t.last_stats().cost, 4.8 * per_m, 1e-9);
}

// On a 40 deg slope rising along x, the body centres of nodes d apart along x are
// d / cos(40 deg) apart: x = 6.2 is 0.8 / 0.766 = 1.044 m from the goal's, so PUTN's
// 1 m rule waits for x = 6.6 (0.522 m), iteration 11, while OMPL's 2-D region of 1 m
// takes x = 6.2 in iteration 10.
TEST(PfRrt, PutnGoalConnectionMeasuresBetweenBodyCentresIn3D) {
  const double k = std::tan(40.0 * M_PI / 180.0);
  const TerrainMap m = make_map(10.0, 0.1, [k](double x, double) { return k * x; });
  PfRrtStar p(RobotSpec{}, line_config(PfRrtGoalConnection::kPutn, 1.0), 1);
  ASSERT_EQ(p.plan(m, {2.2, 5.0, 0.0}, 7.0, 5.0).status, PlanStatus::kOk);
  const auto& wp = p.last_stats().waypoints;
  EXPECT_EQ(p.last_stats().first_solution_iteration, 11);
  ASSERT_GE(wp.size(), 3u);
  EXPECT_NEAR(wp[wp.size() - 2].x, 6.6, 1e-9);
  EXPECT_EQ(wp.back().x, 7.0);

  PfRrtStar t(RobotSpec{}, line_config(PfRrtGoalConnection::kTolerance, 1.0), 1);
  ASSERT_EQ(t.plan(m, {2.2, 5.0, 0.0}, 7.0, 5.0).status, PlanStatus::kOk);
  const auto& tw = t.last_stats().waypoints;
  EXPECT_EQ(t.last_stats().first_solution_iteration, 10);
  ASSERT_GE(tw.size(), 3u);
  EXPECT_NEAR(tw[tw.size() - 2].x, 6.2, 1e-9);
  EXPECT_EQ(tw.back().x, 7.0);  // the straight finish
}

// slice_iterations: the first solution of the line above comes in iteration 10, so the
// search ends at 10 with slices of 5 (the end of the second), at 25 with slices of 25.
TEST(PfRrt, SliceIterationsEndTheSliceOfTheFirstSolution) {
  const TerrainMap m = make_map(10.0, 0.1, [](double, double) { return 0.0; });
  for (const auto& [slice, expected] : std::vector<std::pair<int, unsigned>>{{5, 10u}, {25, 25u}, {3, 12u}}) {
    PfRrtConfig c = line_config(PfRrtGoalConnection::kPutn, 1.0);
    c.stop_at_first_solution = false;
    c.slice_iterations = slice;
    PfRrtStar p(RobotSpec{}, c, 1);
    ASSERT_EQ(p.plan(m, {2.2, 5.0, 0.0}, 7.0, 5.0).status, PlanStatus::kOk);
    EXPECT_EQ(p.last_stats().first_solution_iteration, 10);
    EXPECT_EQ(p.last_stats().iterations, expected) << "slice " << slice;
  }
}

// Foci (0,0,0), (4,0,0), transverse diameter 5: semi-axes 2.5 and sqrt(25 - 16) / 2 = 1.5
// about the centre (2,0,0); the frame's e2 is z x e1 = +y, e3 = e1 x e2 = +z.
TEST(PfRrt, SpheroidPointIsPutnsBallMappedOntoTheSpheroid) {
  const Eigen::Vector3d a(0, 0, 0), b(4, 0, 0);
  const auto at = [&](double u1, double u2, double u3) { return pf_rrt_spheroid_point(a, b, 5.0, u1, u2, u3); };
  EXPECT_TRUE(at(0.5, 0.0, 1.0).isApprox(Eigen::Vector3d(4.5, 0, 0), 1e-12));   // end of the major axis
  EXPECT_TRUE(at(0.5, 0.5, 1.0).isApprox(Eigen::Vector3d(-0.5, 0, 0), 1e-12));  // the other end
  EXPECT_NEAR((at(0.5, 0.25, 1.0) - Eigen::Vector3d(2, 1.5, 0)).norm(), 0.0, 1e-12);  // minor, +y
  EXPECT_NEAR((at(1.0, 0.0, 1.0) - Eigen::Vector3d(2, 0, 1.5)).norm(), 0.0, 1e-12);   // polar 0: +z
  EXPECT_NEAR((at(0.5, 0.0, 0.125) - Eigen::Vector3d(3.25, 0, 0)).norm(), 0.0, 1e-12);  // radius 0.5
  // Below the foci's distance the spheroid is the segment between them.
  EXPECT_NEAR((pf_rrt_spheroid_point(a, b, 3.0, 0.5, 0.25, 1.0) - Eigen::Vector3d(2, 0, 0)).norm(), 0.0, 1e-12);

  // Random draws, foci at different heights: all inside, some near the surface.
  const Eigen::Vector3d p(1.0, 2.0, 0.3), q(6.0, 4.0, 1.1);
  const double c = (q - p).norm() + 1.0;
  Rng rng(7);
  double max_sum = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
    const Eigen::Vector3d x = pf_rrt_spheroid_point(p, q, c, u1, u2, u3);
    const double sum = (x - p).norm() + (x - q).norm();
    ASSERT_LE(sum, c + 1e-9);
    max_sum = std::max(max_sum, sum);
    mean += x / n;
  }
  EXPECT_GT(max_sum, c - 0.01);
  EXPECT_LT((mean - 0.5 * (p + q)).norm(), 0.05);
}

// informed: before the first solution nothing changes (the same draws, the same first
// solution); after it, every sample comes from the spheroid (no goal bias), whose
// transverse diameter at the end is the returned path's length + 1 m: on flat ground the
// length is the cost / (1 + 0.2 / 1.0001).
TEST(PfRrt, InformedSamplingDrawsEverySampleAfterTheFirstSolutionFromTheSpheroid) {
  const TerrainMap m = make_map(20.0, 0.1, [](double, double) { return 0.0; });
  for (const auto connection : {PfRrtGoalConnection::kTolerance, PfRrtGoalConnection::kPutn}) {
    PfRrtConfig c;
    c.iterations = 2000;
    c.goal_connection = connection;
    PfRrtStar plain(RobotSpec{}, c, 3);
    ASSERT_EQ(plain.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0).status, PlanStatus::kOk);
    c.informed = true;
    PfRrtStar inf(RobotSpec{}, c, 3);
    const GlobalPlanResult r = inf.plan(m, {2.0, 10.0, 0.0}, 18.0, 10.0);
    ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
    const PfRrtStats& st = inf.last_stats();
    EXPECT_EQ(plain.last_stats().informed_samples, 0u);
    EXPECT_EQ(st.first_solution_iteration, plain.last_stats().first_solution_iteration);
    ASSERT_GT(st.first_solution_iteration, 0);
    EXPECT_EQ(st.informed_samples, st.iterations - static_cast<unsigned>(st.first_solution_iteration));
    EXPECT_NEAR(st.informed_transverse_m, st.cost / (1.0 + 0.2 / 1.0001) + 1.0, 1e-9);
    EXPECT_GE(st.informed_transverse_m, 16.0 + 1.0);
  }
}

TEST(PfRrt, PutnGoalConnectionNeedsTheGrid) {
  PfRrtConfig c;
  c.set("neighbours", "k_nearest");
  c.set("grid_neighbours", "false");
  EXPECT_NO_THROW(c.validate());
  c.set("goal_connection", "putn");
  try {
    c.validate();
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "pf_rrt.grid_neighbours");
  }
  // Every preset keeps today's connection, no informed sampling and no slices.
  for (const auto& name : PfRrtConfig::preset_names()) {
    const PfRrtConfig p = PfRrtConfig::preset(name);
    EXPECT_EQ(p.goal_connection, PfRrtGoalConnection::kTolerance) << name;
    EXPECT_FALSE(p.informed) << name;
    EXPECT_EQ(p.slice_iterations, 0) << name;
    EXPECT_EQ(p.goal_tolerance_m, 0.2) << name;
  }
}
