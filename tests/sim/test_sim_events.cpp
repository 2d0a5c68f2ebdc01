// Events end a run with their status and time; bad input is an InputError.
#include <gtest/gtest.h>

#include <cmath>

#include "capbench/worlds/error.hpp"
#include "sim_test_util.hpp"
#include "../support/temp_dir.hpp"

namespace capbench::testing {
namespace {

TEST(SimEvents, StatusNames) {
  EXPECT_EQ(to_string(SimStatus::kRunning), "running");
  EXPECT_EQ(to_string(SimStatus::kTippedOver), "tipped_over");
  EXPECT_EQ(to_string(SimStatus::kCollision), "collision");
  EXPECT_EQ(to_string(SimStatus::kStuck), "stuck");
  EXPECT_EQ(to_string(SimStatus::kOutOfMap), "out_of_map");
  EXPECT_EQ(to_string(SimStatus::kNumericalFailure), "numerical_failure");
}

TEST(SimEvents, DrivingIntoATreeIsACollision) {
  World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  w.trees.push_back({10.0, 10.0, 0.25, 5.0, ""});
  Simulation sim(w, scout(), SimConfig{}, {7.0, 10.0, 0.0});
  sim.set_command(0.8, 0.0);
  sim.run_until(10.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kCollision);
  // The nose reaches the trunk after about (3 - 0.465 - 0.25) m at 0.8 m/s plus the ramp.
  EXPECT_GT(sim.event()->time, 2.0);
  EXPECT_LT(sim.event()->time, 4.0);
  EXPECT_LT(sim.state().pose.x, 10.0 - 0.25 - 0.4);
  // The run has ended: stepping changes nothing.
  const double t = sim.time();
  sim.step();
  EXPECT_EQ(sim.time(), t);
}

TEST(SimEvents, WheelBrushingATreeIsACollision) {
  World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  // The trunk's edge is 0.3505 m to the robot's left: clear of the body (half width
  // 0.3495 m) but inside the wheels' outer faces (0.2915 + 0.06 m), so only a wheel touches.
  w.trees.push_back({10.0, 10.0 + 0.3505 + 0.1, 0.1, 5.0, ""});
  Simulation sim(w, scout(), SimConfig{}, {7.0, 10.0, 0.0});
  sim.set_command(0.8, 0.0);
  sim.run_until(8.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kCollision);
  EXPECT_NE(sim.event()->detail.find("wheel"), std::string::npos) << sim.event()->detail;
}

TEST(SimEvents, DrivingOffTheEdgeIsOutOfMap) {
  const World w = world_from(TiltedPlane(0.0, 0.0), 10.0);
  Simulation sim(w, scout(), SimConfig{}, {8.0, 5.0, 0.0});
  sim.set_command(1.0, 0.0);
  sim.run_until(10.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kOutOfMap);
  EXPECT_GT(sim.event()->time, 1.5);
  EXPECT_LT(sim.event()->time, 3.5);
}

TEST(SimEvents, SteepSideSlopeTipsOverWithTime) {
  const World w = slope_world(50.0);
  Simulation sim(w, scout(), SimConfig{}, {10.0, 10.0, M_PI / 2});
  sim.run_until(5.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kTippedOver);
  EXPECT_GT(sim.event()->time, 0.0);
  EXPECT_LT(sim.event()->time, 3.0);
}

TEST(SimEvents, CustomTipThresholdIsHonoured) {
  const World w = slope_world(25.0);
  SimConfig cfg;
  cfg.tip_angle_deg = 20.0;  // a conservative operator limit
  Simulation sim(w, scout(), cfg, {10.0, 10.0, M_PI / 2});
  sim.step();
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kTippedOver);
}

TEST(SimEvents, PushingAgainstAWallIsStuck) {
  // A 1.5 m step the robot cannot climb: it pushes its nose against it.
  class Wall final : public Surface {
   public:
    double height(double x, double) const override { return x > 10.0 ? 1.5 : 0.0; }
    Eigen::Vector2d gradient(double, double) const override { return {0.0, 0.0}; }
  };
  const World w = world_from(Wall(), 20.0);
  SimConfig cfg;
  cfg.stuck_window_s = 3.0;
  Simulation sim(w, scout(), cfg, {8.5, 10.0, 0.0});
  sim.set_command(0.5, 0.0);
  sim.run_until(20.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kStuck) << sim.event()->detail;
  EXPECT_GT(sim.event()->time, 3.0);
}

TEST(SimEvents, StandingStillOrPivotingIsNotStuck) {
  const World w = world_from(TiltedPlane(0.0, 0.0), 20.0);
  SimConfig cfg;
  cfg.stuck_window_s = 2.0;
  Simulation still(w, scout(), cfg, {10.0, 10.0, 0.0}), turn(w, scout(), cfg, {10.0, 10.0, 0.0});
  still.run_until(6.0);
  turn.set_command(0.0, 0.5);
  turn.run_until(6.0);
  EXPECT_EQ(still.status(), SimStatus::kRunning);
  EXPECT_EQ(turn.status(), SimStatus::kRunning);
}

TEST(SimInput, StartOffTheMapOrInATreeIsRejected) {
  World w = world_from(TiltedPlane(0.0, 0.0), 10.0);
  w.trees.push_back({5.0, 5.0, 0.2, 5.0, ""});
  EXPECT_THROW(Simulation(w, scout(), SimConfig{}, {-1.0, 5.0, 0.0}), InputError);
  EXPECT_THROW(Simulation(w, scout(), SimConfig{}, {5.0, 5.1, 0.0}), InputError);
  EXPECT_THROW(Simulation(w, scout(), SimConfig{}, {5.5, 5.0, 0.0}), InputError);  // the body overlaps the trunk
  EXPECT_NO_THROW(Simulation(w, scout(), SimConfig{}, {6.5, 5.0, 0.0}));
}

TEST(SimInput, BadConfigNamesTheField) {
  const World w = world_from(TiltedPlane(0.0, 0.0), 10.0);
  SimConfig cfg;
  cfg.physics_hz = -5.0;
  try {
    Simulation sim(w, scout(), cfg, {5.0, 5.0, 0.0});
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "sim.physics_hz");
    EXPECT_NE(std::string(e.what()).find("must be in"), std::string::npos);
  }
}

TEST(SimInput, RobotFileWithUnknownKeyOrNegativeMassIsRejected) {
  TempDir dir;
  const std::string base = read_file(source_dir() + "/worlds/robots/scout2.yaml");
  const std::string unknown = dir.write("unknown.yaml", base + "wheel_count: 6\n");
  EXPECT_THROW(load_robot(unknown), InputError);
  std::string neg = base;
  neg.replace(neg.find("mass: 62.0"), 10, "mass: -62.0");
  const std::string negative = dir.write("negative.yaml", neg);
  try {
    load_robot(negative);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "mass");
  }
  EXPECT_NO_THROW(load_robot(dir.write("ok.yaml", base)));
}

}  // namespace
}  // namespace capbench::testing
