// Closed-loop episodes (Alg. 1) on analytic worlds: the paper's flat-ground check,
// repeatability, and one scenario per failure status.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "../support/temp_dir.hpp"
#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A plane z = tan(slope) * x over [0, size_x] x [0, size_y], optional trees.
World plane_world(double size_x, double size_y, double slope_deg = 0.0, std::vector<Tree> trees = {}) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = static_cast<int>(std::lround(size_x / g.resolution)) + 1;
  g.ny = static_cast<int>(std::lround(size_y / g.resolution)) + 1;
  std::vector<double> h(static_cast<std::size_t>(g.nx) * g.ny);
  const double k = std::tan(slope_deg * kPi / 180.0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = k * g.x_of(i);
  World w;
  w.name = "plane";
  w.ground = Heightfield(g, std::move(h), "plane");
  w.trees = std::move(trees);
  w.robot_file = testing::source_dir() + "/worlds/robots/scout2.yaml";
  return w;
}

// A flat world of size_x x size_y m whose height at x is profile(x).
World profile_world(double size_x, double size_y, const std::function<double(double)>& profile) {
  World w = plane_world(size_x, size_y);
  const GridGeometry g = w.ground.geometry();
  std::vector<double> h = w.ground.data();
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = profile(g.x_of(i));
  w.ground = Heightfield(g, std::move(h), "profile");
  return w;
}

RobotSpec scout() { return load_robot(testing::source_dir() + "/worlds/robots/scout2.yaml"); }

EpisodeTask task(double sx, double sy, double syaw, double gx, double gy) {
  EpisodeTask t;
  t.name = "test";
  t.start = {sx, sy, syaw};
  t.goal_x = gx;
  t.goal_y = gy;
  return t;
}

LocalPlannerInstance cap(const RobotSpec& robot, std::vector<std::pair<std::string, std::string>> set = {}) {
  return make_local_planner("cap", robot, set);
}

// Planners that fail in the ways a real one can.
class ThrowingPlanner final : public LocalPlanner {
 public:
  std::string name() const override { return "throws"; }
  MotionLimits limits() const override { return {0.8, 0.3, 1.0, 1.0}; }
  PlanResult plan(const PlanningProblem&) override { throw std::runtime_error("solver exploded"); }
  void reset() override {}
};

class NanPlanner final : public LocalPlanner {
 public:
  std::string name() const override { return "nan"; }
  MotionLimits limits() const override { return {0.8, 0.3, 1.0, 1.0}; }
  PlanResult plan(const PlanningProblem& p) override {
    PlanResult r;
    r.status = PlanStatus::kOk;
    r.trajectory.poses = {p.state.pose, {std::numeric_limits<double>::quiet_NaN(), p.state.pose.y, 0.0}};
    r.trajectory.dt = {0.3};
    return r;
  }
  void reset() override {}
};

// Drives the straight line along the start heading at `speed`, blind to the terrain.
class LinePlanner final : public LocalPlanner {
 public:
  explicit LinePlanner(double speed) : speed_(speed) {}
  std::string name() const override { return "line"; }
  MotionLimits limits() const override { return {0.8, 0.3, 1.0, 1.0}; }
  PlanResult plan(const PlanningProblem& p) override {
    if (!have_) heading_ = p.state.pose.yaw, have_ = true;
    PlanResult r;
    r.status = PlanStatus::kOk;
    Pose2 q = p.state.pose;
    q.yaw = heading_;
    for (int k = 0; k <= 20; ++k) {
      r.trajectory.poses.push_back({q.x + std::cos(heading_) * speed_ * 0.2 * k, q.y + std::sin(heading_) * speed_ * 0.2 * k,
                                    heading_});
      if (k) r.trajectory.dt.push_back(0.2);
    }
    return r;
  }
  void reset() override { have_ = false; }

 private:
  double speed_, heading_ = 0.0;
  bool have_ = false;
};

nlohmann::ordered_json summary_of(const EpisodeResult& r, const EpisodeTask& t, const EpisodeConfig& cfg,
                                  const RobotSpec& robot, const std::string& planner) {
  EpisodeProvenance p;
  p.world_name = "plane";
  p.planner = planner;
  p.seed = cfg.sim.seed;
  p.git_revision = "test";
  return episode_summary(r, t, cfg, GroundContact{}, robot, p);
}

// Writes the output directory and reads summary.json back: every status must land there.
nlohmann::json written_summary(const EpisodeResult& r, const EpisodeTask& t, const EpisodeConfig& cfg,
                               const RobotSpec& robot, const std::string& planner) {
  testing::TempDir dir;
  write_episode_output(dir.path(), r, summary_of(r, t, cfg, robot, planner));
  return nlohmann::json::parse(testing::read_file(dir.file("summary.json")));
}

TEST(Episode, FlatGroundGoalTenMetresAheadWithCap) {
  const World w = plane_world(24, 12);
  const RobotSpec robot = scout();
  const auto t = task(4, 6, 0, 14, 6);
  auto p = cap(robot);
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, *p.planner, cfg);
  ASSERT_EQ(r.status, EpisodeStatus::kReached) << r.detail;
  ASSERT_TRUE(r.time_to_goal.has_value());
  // 10 m at v_max = 0.8 m/s plus an acceleration and a braking ramp at a_max = 0.5
  // m/s^2 (each costs v_max / (2 a_max) = 0.8 s over cruising).
  const double nominal = 10.0 / 0.8 + 2 * 0.8 / (2 * 0.5);
  std::printf("flat episode: T %.3f s (nominal %.3f), Upsilon %.4f rad, path %.3f m\n", *r.time_to_goal, nominal,
              r.upsilon, r.path_length);
  EXPECT_NEAR(*r.time_to_goal, nominal, 0.2 * nominal);
  EXPECT_LT(r.upsilon, 0.02);
  EXPECT_NEAR(r.path_length, 9.7, 0.5);
  EXPECT_EQ(r.time_h_zero, 0.0);
  EXPECT_GT(r.min_stability_margin, 0.5);  // flat: about atan(0.249 / 0.35)
  EXPECT_GT(r.replans.size(), 100u);
  EXPECT_EQ(r.plan_latency_ms.size(), r.replans.size());
  const auto j = written_summary(r, t, cfg, robot, "cap");
  EXPECT_EQ(j["status"], "reached");
  EXPECT_EQ(j["success"], true);
  EXPECT_DOUBLE_EQ(j["metrics"]["upsilon_rad"].get<double>(), r.upsilon);
}

TEST(Episode, SameEpisodeTwiceIsBitwiseIdentical) {
  const World w = plane_world(16, 10, 8.0);
  const RobotSpec robot = scout();
  const auto t = task(3, 4, 0.3, 9, 7);
  EpisodeConfig cfg;
  cfg.sim.imu_noise_rad = 0.002;  // exercise the seeded noise stream too
  cfg.sim.map_noise_m = 0.01;
  cfg.sim.seed = 42;
  std::string csv[2];
  nlohmann::ordered_json sum[2];
  for (int k = 0; k < 2; ++k) {
    auto p = cap(robot);
    const EpisodeResult r = run_episode(w, robot, t, *p.planner, cfg);
    EXPECT_EQ(r.status, EpisodeStatus::kReached) << r.detail;
    csv[k] = timeseries_csv(r) + trajectories_csv(r);
    sum[k] = summary_of(r, t, cfg, robot, "cap");
    sum[k].erase("timing");
  }
  EXPECT_EQ(csv[0], csv[1]);
  EXPECT_EQ(sum[0].dump(2), sum[1].dump(2));
}

TEST(Episode, PlannerExceptionEndsTheEpisodeNotTheProgram) {
  const World w = plane_world(12, 12);
  const RobotSpec robot = scout();
  const auto t = task(3, 6, 0, 9, 6);
  ThrowingPlanner p;
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kPlannerFailure);
  EXPECT_NE(r.detail.find("solver exploded"), std::string::npos);
  EXPECT_EQ(written_summary(r, t, cfg, robot, "throws")["status"], "planner_failure");
}

TEST(Episode, NanTrajectoryIsANumericalFailure) {
  const World w = plane_world(12, 12);
  const RobotSpec robot = scout();
  const auto t = task(3, 6, 0, 9, 6);
  NanPlanner p;
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kNumericalFailure);
  EXPECT_EQ(written_summary(r, t, cfg, robot, "nan")["status"], "numerical_failure");
}

TEST(Episode, TinyTimeout) {
  const World w = plane_world(12, 12);
  const RobotSpec robot = scout();
  const auto t = task(3, 6, 0, 9, 6);
  auto p = cap(robot);
  EpisodeConfig cfg;
  cfg.timeout_s = 1.0;
  const EpisodeResult r = run_episode(w, robot, t, *p.planner, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kTimeout);
  EXPECT_NEAR(r.end_time, 1.0, 1e-9);
  EXPECT_FALSE(r.time_to_goal.has_value());
  const auto j = written_summary(r, t, cfg, robot, "cap");
  EXPECT_EQ(j["status"], "timeout");
  EXPECT_TRUE(j["metrics"]["time_to_goal_s"].is_null());
}

TEST(Episode, DrivingIntoATreeIsACollision) {
  Tree tree;
  tree.x = 8;
  tree.y = 6;
  tree.radius = 0.3;
  const World w = plane_world(14, 12, 0.0, {tree});
  const RobotSpec robot = scout();
  const auto t = task(3, 6, 0, 12, 6);
  LinePlanner p(0.6);
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kCollision) << r.detail;
  EXPECT_LT(r.series.back().x, 8.0);
  EXPECT_EQ(written_summary(r, t, cfg, robot, "line")["status"], "collision");
}

TEST(Episode, StartOnAFiftyDegreeSlopeTipsOver) {
  // Across the fall line, so the roll (limit about 40 deg) is the full 50 deg.
  World w = plane_world(12, 12, 50.0);
  w.contact = {1.5, 1.5};  // ground that grips: the robot tips instead of sliding
  const RobotSpec robot = scout();
  const auto t = task(6, 4, kPi / 2, 6, 9);
  auto p = cap(robot);
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, *p.planner, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kTippedOver) << r.detail;
  EXPECT_LT(r.min_stability_margin, 0.0);
  EXPECT_EQ(written_summary(r, t, cfg, robot, "cap")["status"], "tipped_over");
}

TEST(Episode, DrivingIntoAWallIsATerrainCollision) {
  // A 1 m terrain step (not a tree) across the path at x = 8: the body's nose meets it.
  const World w = profile_world(14, 10, [](double x) { return x >= 8.0 ? 1.0 : 0.0; });
  const RobotSpec robot = scout();
  const auto t = task(4, 5, 0, 12, 5);
  LinePlanner p(0.5);
  EpisodeConfig cfg;
  cfg.timeout_s = 40;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kTerrainCollision) << r.detail;
  EXPECT_EQ(written_summary(r, t, cfg, robot, "line")["status"], "terrain_collision");
}

TEST(Episode, PushingUpAFaceTooSlipperyToClimbIsStuck) {
  // A 10 deg face from x = 7 on ground of mu 0.1 (< tan 10 deg): the wheels spin.
  World w = profile_world(14, 10, [](double x) { return std::max(0.0, x - 7.0) * std::tan(10.0 * kPi / 180); });
  w.contact = {0.1, 0.1};
  const RobotSpec robot = scout();
  const auto t = task(5, 5, 0, 12, 5);
  LinePlanner p(0.5);
  EpisodeConfig cfg;
  cfg.timeout_s = 40;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kStuck) << r.detail;
  // The metric's own stuck detector agrees that the robot stopped making progress.
  EXPECT_TRUE(r.stuck_at.has_value());
  EXPECT_EQ(written_summary(r, t, cfg, robot, "line")["status"], "stuck");
}

TEST(Episode, DrivingOffTheMapIsOutOfMap) {
  const World w = plane_world(10, 10);
  const RobotSpec robot = scout();
  // The goal is behind; the blind line planner drives forward off the edge at x = 10.
  const auto t = task(7, 5, 0, 2, 5);
  LinePlanner p(0.8);
  const EpisodeConfig cfg;
  const EpisodeResult r = run_episode(w, robot, t, p, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kOutOfMap) << r.detail;
  EXPECT_EQ(written_summary(r, t, cfg, robot, "line")["status"], "out_of_map");
}

TEST(Episode, ChargedComputeTimeStillReachesTheGoal) {
  const World w = plane_world(16, 10);
  const RobotSpec robot = scout();
  const auto t = task(3, 5, 0, 9, 5);
  auto p = cap(robot);
  EpisodeConfig cfg;
  cfg.charge_compute_time = true;
  const EpisodeResult r = run_episode(w, robot, t, *p.planner, cfg);
  EXPECT_EQ(r.status, EpisodeStatus::kReached) << r.detail;
}

TEST(Episode, InvalidConfigAndStartAreInputErrors) {
  const World w = plane_world(10, 10);
  const RobotSpec robot = scout();
  auto p = cap(robot);
  EpisodeConfig cfg;
  cfg.control_hz = 30;  // 1000 / 30 is not an integer
  try {
    run_episode(w, robot, task(3, 5, 0, 8, 5), *p.planner, cfg);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "episode.control_hz");
  }
  EXPECT_THROW(run_episode(w, robot, task(30, 5, 0, 8, 5), *p.planner, EpisodeConfig{}), InputError);
}

TEST(Episode, SettingsRouteByPrefix) {
  EpisodeConfig cfg;
  EXPECT_TRUE(apply_episode_setting(cfg, "episode.replan_hz", "5"));
  EXPECT_EQ(cfg.replan_hz, 5.0);
  EXPECT_TRUE(apply_episode_setting(cfg, "mpc.horizon", "12"));
  EXPECT_EQ(cfg.mpc.horizon, 12);
  EXPECT_TRUE(apply_episode_setting(cfg, "sim.physics_hz", "500"));
  EXPECT_EQ(cfg.sim.physics_hz, 500.0);
  EXPECT_TRUE(apply_episode_setting(cfg, "episode.charge_compute_time", "true"));
  EXPECT_TRUE(cfg.charge_compute_time);
  EXPECT_FALSE(apply_episode_setting(cfg, "cap.w_capsize", "0"));
  EXPECT_THROW(apply_episode_setting(cfg, "episode.nope", "1"), InputError);
  EXPECT_THROW(apply_episode_setting(cfg, "mpc.dt", "abc"), InputError);
  const RobotSpec robot = scout();
  EXPECT_THROW(make_local_planner("teb9000", robot, {}), InputError);
  EXPECT_THROW(make_local_planner("cap", robot, {{"cap.no_such_key", "1"}}), InputError);
  EXPECT_THROW(make_local_planner("cap", robot, {{"other.w_capsize", "1"}}), InputError);
  const auto p = make_local_planner("cap", robot, {{"cap.w_capsize", "0"}, {"cap.model", "paper"}});
  EXPECT_EQ(p.config["w_capsize"], 0.0);
  EXPECT_EQ(p.config["model"], "paper");
}

TEST(Episode, BodyUpMatchesTheZyxConvention) {
  // Pitch positive = nose down: the body z axis tilts forward (+x) at yaw 0.
  const Eigen::Vector3d a = body_up(0.0, 0.2, 0.0);
  EXPECT_NEAR(a.x(), std::sin(0.2), 1e-12);
  EXPECT_NEAR(a.z(), std::cos(0.2), 1e-12);
  const Eigen::Vector3d b = body_up(0.3, 0.0, kPi / 2);
  EXPECT_NEAR(b.x(), std::sin(0.3), 1e-12);
  EXPECT_NEAR(b.norm(), 1.0, 1e-12);
}


// Eq. 8 on the Scout's contacts (h 0.35, track 0.583, wheelbase 0.498): on a 37 deg
// plane a pose headed up the fall line tips (pitch limit atan(0.249/0.35) = 35.4 deg),
// one headed across it stands (roll limit atan(0.2915/0.35) = 39.8 deg); a pose off
// the map counts too.
TEST(Untraversable, PosesOutsideTheTraversableSetAreCounted) {
  const World w = plane_world(10, 10, 37.0);
  const TerrainMap map(w.ground);
  const RobotModel m;
  TimedTrajectory up, across;
  for (int k = 0; k < 4; ++k) {
    up.poses.push_back({3.0 + 0.5 * k, 5.0, 0.0});
    across.poses.push_back({5.0, 3.0 + 0.5 * k, M_PI / 2});
  }
  up.dt.assign(3, 0.5);
  across.dt.assign(3, 0.5);
  EXPECT_EQ(untraversable_poses(up, map, m), 4);
  EXPECT_EQ(untraversable_poses(across, map, m), 0);
  across.poses.back().x = 11.0;  // off the map
  EXPECT_EQ(untraversable_poses(across, map, m), 1);
  // At 34 deg both headings stand.
  const World gentle = plane_world(10, 10, 34.0);
  EXPECT_EQ(untraversable_poses(up, TerrainMap(gentle.ground), m), 0);
}

// The tracker drives under the planner's limits unless mpc.limits = own.
TEST(TrackerLimits, ThePlannersByDefaultTheirOwnWhenAsked) {
  const RobotSpec robot = scout();
  const auto cap = make_local_planner("cap", robot, {{"cap.a_max", "0.5"}, {"cap.v_max", "0.7"}});
  EpisodeConfig cfg;
  EXPECT_EQ(cfg.mpc.limits, "planner");
  const EpisodeConfig r = with_planner_limits(cfg, *cap.planner);
  EXPECT_EQ(r.mpc.accel_max, 0.5);
  EXPECT_EQ(r.mpc.v_max, 0.7);
  EXPECT_EQ(r.mpc.v_min, -0.2);  // CAP's v_max_backwards
  EXPECT_EQ(r.mpc.omega_max, 1.0);
  const auto putn = make_local_planner("putn", robot, {});
  EXPECT_EQ(with_planner_limits(cfg, *putn.planner).mpc.v_min, 0.0);  // forward only
  cfg.mpc.limits = "own";
  const EpisodeConfig own = with_planner_limits(cfg, *cap.planner);
  EXPECT_EQ(own.mpc.accel_max, MpcConfig{}.accel_max);
  EXPECT_EQ(own.mpc.v_min, MpcConfig{}.v_min);
}

}  // namespace
}  // namespace capbench
