// PUTN-like: PF-RRT* + GPR + NMPC on a flat world with trees (target only and with a
// global path), on a slope (terrain-projected dynamics) and on forest's default task.
#include <gtest/gtest.h>

#include <tuple>

#include <cmath>

#include "../planners/plane_map.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/putn_planner.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/world.hpp"
#include "local_world.hpp"
#include "moving_map.hpp"
#include "settings_check.hpp"

namespace capbench {
namespace {

using testing::forest_map;
using testing::min_clearance;

PlanningProblem problem(const TerrainMap& map, double gx, double gy) {
  PlanningProblem pb;
  pb.map = &map;
  pb.state.pose = {0.0, 0.0, 0.0};
  pb.goal_x = gx;
  pb.goal_y = gy;
  return pb;
}

// Drives the robot kinematically along each plan's first 0.1 s, as a perfect tracker
// would, and returns the visited poses.
std::vector<Pose2> roll_out(PutnPlanner& p, PlanningProblem pb, int steps, int* failures) {
  std::vector<Pose2> visited{pb.state.pose};
  *failures = 0;
  for (int i = 0; i < steps; ++i) {
    const PlanResult r = p.plan(pb);
    if (r.status != PlanStatus::kOk) {
      ++*failures;
      continue;
    }
    const Pose2 next = r.trajectory.at_time(0.1);
    const Pose2 prev = pb.state.pose;
    pb.state.v = std::hypot(next.x - prev.x, next.y - prev.y) / 0.1;
    pb.state.omega = wrap_angle(next.yaw - prev.yaw) / 0.1;
    pb.state.pose = next;
    pb.state.t += 0.1;
    visited.push_back(next);
    if (std::hypot(next.x - pb.goal_x, next.y - pb.goal_y) < 0.3) break;
  }
  return visited;
}

TEST(PutnPlanner, TargetOnlyRunsPfRrtAndPredictsAFeasibleTrajectory) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  PutnPlanner putn(RobotSpec{});
  const PlanResult r = putn.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_EQ(putn.tree_plans(), 1);
  ASSERT_EQ(r.trajectory.poses.size(), 11u);  // x_0..x_N
  for (double dt : r.trajectory.dt) EXPECT_EQ(dt, 0.2);
  for (double tau : putn.path_tau()) {
    EXPECT_GE(tau, 0.0);
    EXPECT_LE(tau, 1.0);
  }
  const auto& u = putn.inputs();
  for (std::size_t k = 0; k < u.size(); k += 2) {
    EXPECT_GE(u[k], -1e-9);
    EXPECT_LE(u[k], 0.8 + 1e-9);
    EXPECT_LE(std::abs(u[k + 1]), 1.0 + 1e-9);
  }
  EXPECT_LE(u[0], 0.5 * 0.2 + 1e-9);  // from rest, within a_max T
}

TEST(PutnPlanner, ClosedKinematicLoopReachesTheGoalClearOfTrees) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  PutnPlanner putn(RobotSpec{});
  int failures = 0;
  const auto visited = roll_out(putn, problem(map, 6.0, 0.0), 250, &failures);
  EXPECT_EQ(failures, 0);
  EXPECT_LT(std::hypot(visited.back().x - 6.0, visited.back().y), 0.3);
  TimedTrajectory t;
  t.poses = visited;
  t.dt.assign(visited.size() - 1, 0.1);
  EXPECT_GT(min_clearance(map, t), 0.35);
  EXPECT_GT(putn.tree_plans(), 10);  // re-planned its tree every call
}

// The defect of the first version: target only, the goal beyond the local map was
// clamped into a tree, PF-RRT* rejected that goal (infeasible_start) at every replan
// and the robot never moved.
TEST(PutnPlanner, ClampedGoalInsideATreeMovesToAFreePoint) {
  const TerrainMap map = forest_map(-4, -4, 8, {{3.7, 0.0, 0.2}});  // the clamp point of goal (10, 0)
  PutnPlanner putn(RobotSpec{});
  const PlanResult r = putn.plan(problem(map, 10.0, 0.0));
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  ASSERT_GE(putn.smoothed_path().size(), 2u);
  const Pose2& end = putn.smoothed_path().back();
  // PF-RRT*'s body lattice (half-width 0.3495 m) clears the trunk from every side.
  EXPECT_GT(map.clearance(end.x, end.y), 0.5 * RobotSpec{}.body_width);
  EXPECT_LE(std::hypot(end.x - 3.7, end.y), putn.config().goal_search_m + 0.3);
  EXPECT_GT(end.x, 2.0);  // still on the way to the goal
  // With the capbench tree the goal needs the disc's clearance, the circumradius plus 0.1.
  PutnConfig old;
  old.set("tree.preset", "capbench");
  PutnPlanner disc(RobotSpec{}, old);
  ASSERT_EQ(disc.plan(problem(map, 10.0, 0.0)).status, PlanStatus::kOk);
  const Pose2& end_disc = disc.smoothed_path().back();
  EXPECT_GT(map.clearance(end_disc.x, end_disc.y), 0.5 * std::hypot(RobotSpec{}.body_length, RobotSpec{}.body_width));
}

TEST(PutnPlanner, TargetOnlyFlatWorldWithScatteredTreesReachesTheGoalOnAMovingMap) {
  const Heightfield world = testing::flat_forest(16.0, testing::trees_on_the_clamp_point());
  PutnPlanner putn(RobotSpec{});
  const auto run = testing::roll_out_moving(putn, world, {1.0, 8.0, 0.0}, 15.0, 8.0, 400);
  EXPECT_EQ(run.first_status, PlanStatus::kOk);
  EXPECT_TRUE(run.reached) << "ended at " << run.visited.back().x << ", " << run.visited.back().y;
  const TerrainMap whole(world);
  TimedTrajectory t;
  t.poses = run.visited;
  t.dt.assign(run.visited.size() - 1, 0.1);
  // PUTN's body check keeps the path's body lattice (half-width 0.3495 m) off trunk
  // samples with no margin; smoothing and the NMPC cut a few centimetres more.
  EXPECT_GT(min_clearance(whole, t), 0.3);
}

TEST(PutnPlanner, FollowsAGivenGlobalPathWithoutATree) {
  const TerrainMap map = forest_map(-4, -4, 12, {});
  GlobalPath gp;
  for (int i = 0; i <= 60; ++i) gp.poses.push_back({0.1 * i, 1.0 - std::cos(M_PI * 0.1 * i / 6.0), 0.0});
  gp.spacing = 0.1;
  PlanningProblem pb = problem(map, 6.0, 2.0);
  pb.global_path = &gp;
  PutnPlanner putn(RobotSpec{});
  int failures = 0;
  const auto visited = roll_out(putn, pb, 250, &failures);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(putn.tree_plans(), 0);
  EXPECT_LT(std::hypot(visited.back().x - 6.0, visited.back().y - 2.0), 0.3);
  double dev = 0.0;
  for (const auto& p : visited) dev = std::max(dev, std::abs(p.y - (1.0 - std::cos(M_PI * p.x / 6.0))));
  EXPECT_LT(dev, 0.25);
}

TEST(PutnPlanner, SlopeProjectsTheSpeed) {
  // Up a 20 deg plane the plane speed of the prediction is v cos(20 deg).
  const double slope = 20.0 * M_PI / 180.0;
  const TerrainMap map = testing::plane_map(slope, 0.0, -4, -4, 12, 8);
  PutnPlanner putn(RobotSpec{});
  PlanningProblem pb = problem(map, 6.0, 0.0);
  pb.state.v = 0.6;
  const PlanResult r = putn.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const double v0 = putn.inputs()[0];
  const double dx = r.trajectory.poses[1].x - r.trajectory.poses[0].x;
  EXPECT_NEAR(dx / 0.2, v0 * std::cos(slope), 1e-6);
  EXPECT_GT(v0, 0.3);
}

// nmpc_terrain = imu (PUTN's MPC.py): the factors come from the robot's attitude and
// heading, not from the map: on the same 20 deg plane with the IMU reading 0.1 rad of
// pitch the plane speed is v cos(0.1).
TEST(PutnPlanner, ImuTerrainUsesTheCurrentAttitude) {
  RobotState s;
  s.pitch = 0.3;
  s.roll = 0.1;
  auto [cx, cy] = putn_imu_terrain_factors(s);  // yaw 0
  EXPECT_NEAR(cx, std::cos(0.3), 1e-15);
  EXPECT_NEAR(cy, std::cos(0.1), 1e-15);
  s.pose.yaw = M_PI / 2;
  std::tie(cx, cy) = putn_imu_terrain_factors(s);
  EXPECT_NEAR(cx, std::cos(0.1), 1e-12);
  EXPECT_NEAR(cy, std::cos(0.3), 1e-12);

  const TerrainMap map = testing::plane_map(20.0 * M_PI / 180.0, 0.0, -4, -4, 12, 8);
  PutnConfig c;
  c.set("nmpc_terrain", "imu");
  PutnPlanner putn(RobotSpec{}, c);
  PlanningProblem pb = problem(map, 6.0, 0.0);
  pb.state.v = 0.6;
  pb.state.pitch = 0.1;
  const PlanResult r = putn.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  const double dx = r.trajectory.poses[1].x - r.trajectory.poses[0].x;
  EXPECT_NEAR(dx / 0.2, putn.inputs()[0] * std::cos(0.1), 1e-6);
  EXPECT_THROW(c.set("nmpc_terrain", "lidar"), InputError);
}

TEST(PutnPlanner, ForestDefaultTaskWithGlobalPath) {
  const World w = load_world(CAPBENCH_SOURCE_DIR "/worlds/forest.yaml");
  const TerrainMap world_map(w.mapped_heights());
  const Task& task = w.tasks.front();
  auto src = make_global_path_source("pf_rrt", RobotSpec{}, 1);
  const GlobalPlanResult gp = src->plan(world_map, task.start, task.goal_x, task.goal_y);
  ASSERT_EQ(gp.status, PlanStatus::kOk) << gp.message;
  const TerrainMap local(w.mapped_heights().crop(task.start.x, task.start.y, 8.0, 8.0));
  PlanningProblem pb;
  pb.map = &local;
  pb.state.pose = task.start;
  pb.goal_x = task.goal_x;
  pb.goal_y = task.goal_y;
  pb.global_path = &gp.path;
  PutnPlanner putn(RobotSpec{});
  const PlanResult r = putn.plan(pb);
  ASSERT_EQ(r.status, PlanStatus::kOk) << r.message;
  EXPECT_GT(min_clearance(local, r.trajectory), 0.35);
  EXPECT_GT(r.trajectory.length(), 0.05);
}

TEST(PutnPlanner, DeterministicAndConfigErrors) {
  const TerrainMap map = forest_map(-4, -4, 12, testing::scattered_trees());
  PutnPlanner a(RobotSpec{}), b(RobotSpec{});
  const PlanResult ra = a.plan(problem(map, 6.0, 0.0)), rb = b.plan(problem(map, 6.0, 0.0));
  ASSERT_EQ(ra.trajectory.poses.size(), rb.trajectory.poses.size());
  for (std::size_t k = 0; k < ra.trajectory.poses.size(); ++k) {
    EXPECT_EQ(ra.trajectory.poses[k].x, rb.trajectory.poses[k].x);
    EXPECT_EQ(ra.trajectory.poses[k].y, rb.trajectory.poses[k].y);
  }
  PutnConfig c;
  EXPECT_THROW(c.set("nmpc_horizon", "1"), InputError);
  EXPECT_THROW(c.set("tree.nope", "1"), InputError);
  c.set("tree.iterations", "800");
  EXPECT_EQ(c.tree.iterations, 800);
  try {
    c.set("r_v", "-1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "putn.r_v");
  }
}

TEST(PutnPlanner, SettingsDeclareEveryFieldAndRoundTrip) {
  PutnConfig c;
  const auto keys = settings::keys(settings::of(c), "");
  EXPECT_EQ(keys.size(), 3u + 14u + 8u + 1u + 35u);  // gpr, nmpc, own, seed, tree
  for (const char* k : {"gpr_length_scale", "nmpc_horizon", "q_yaw", "nmpc_max_iterations", "v_ref_min", "seed",
                        "tree.iterations", "tree.check_resolution_m", "tree.grid_neighbours",
                        "tree.traversability.w_slope_per_deg"})
    EXPECT_TRUE(testing::has_key(keys, k)) << k;
  EXPECT_EQ(c.tree.iterations, 1500);  // PUTN's own, smaller budget
  testing::expect_unknown_key([&] { c.set("tree.steer", "1"); }, "putn.tree.steer");
  testing::expect_unknown_key([&] { c.set("horizon", "8"); }, "putn.horizon");
  try {
    c.set("seed", "-3");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "putn.seed");
  }
  try {
    c.set("v_ref_min", "0.9");  // above v_max
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "putn.v_ref_min");
    EXPECT_NE(e.rule().find("v_max"), std::string::npos) << e.rule();
  }
  try {
    c.set("tree.traversability.ratio_max", "0.01");  // below ratio_min
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "putn.tree.traversability.ratio_max");
  }
  // tree.preset replaces the tree config, keeping PUTN-like's budget.
  c.set("tree.steer_m", "0.8");
  c.set("tree.preset", "capbench");
  EXPECT_EQ(c.tree.preset_name, "capbench");
  EXPECT_DOUBLE_EQ(c.tree.steer_m, 1.0);
  EXPECT_EQ(c.tree.edge_check, PfRrtEdgeCheck::kDisc);
  EXPECT_EQ(c.tree.iterations, 1500);
  try {
    c.set("tree.preset", "nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "putn.tree.preset");
  }
  EXPECT_EQ(c.tree.preset_name, "capbench");  // unchanged by the bad value
  c.set("seed", "18446744073709551615");
  c.set("nmpc_horizon", "8");
  c.set("tree.steer_m", "0.8");
  c.set("tree.stop_at_first_solution", "true");
  c.set("gpr_sigma_n", "0.2");
  EXPECT_EQ(c.seed, 18446744073709551615ull);
  testing::expect_round_trip(c, [](PutnConfig& d, const std::string& k, const std::string& v) { d.set(k, v); });
}

}  // namespace
}  // namespace capbench
