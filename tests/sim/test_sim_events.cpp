// Events end a run with their status and time; bad input is an InputError.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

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
  const World w = with_mu(slope_world(50.0), 1.5);  // grips: it tips instead of sliding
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

// A profile along x: flat at z0 up to x0, then the given shape.
class Profile final : public Surface {
 public:
  explicit Profile(std::function<double(double)> z) : z_(std::move(z)) {}
  double height(double x, double) const override { return z_(x); }
  Eigen::Vector2d gradient(double x, double) const override { return {(z_(x + 1e-4) - z_(x - 1e-4)) / 2e-4, 0.0}; }

 private:
  std::function<double(double)> z_;
};

// Drives at v toward +x from (x, 10) until an event or t_end; returns the event.
std::optional<SimEvent> drive_into(const World& w, double x, double v, double t_end, SimConfig cfg = {}) {
  Simulation sim(w, scout(), cfg, {x, 10.0, 0.0});
  sim.set_command(v, 0.0);
  sim.run_until(t_end);
  return sim.event();
}

TEST(SimEvents, ARampSteeperThanTheApproachAngleIsATerrainCollision) {
  // 45 deg against the Scout's approach angle atan(0.135 / 0.216) = 32 deg: the
  // body's front overhang meets the ramp before the front wheels do.
  const World w = world_from(Profile([](double x) { return std::max(0.0, x - 10.0); }), 20.0);
  const auto e = drive_into(w, 8.5, 0.3, 10.0);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->status, SimStatus::kTerrainCollision) << e->detail;
  EXPECT_NE(e->detail.find("body touched the terrain at (10."), std::string::npos) << e->detail;
}

TEST(SimEvents, AStepAboveTheGroundClearanceIsATerrainCollision) {
  // 0.25 m against 0.135 m of ground clearance; the face rises over one 0.1 m cell.
  const World w = world_from(Profile([](double x) { return std::clamp((x - 10.0) * 2.5, 0.0, 0.25); }), 20.0);
  const auto e = drive_into(w, 8.5, 0.3, 10.0);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->status, SimStatus::kTerrainCollision) << e->detail;
}

TEST(SimEvents, BodyOnAPillarWithTheWheelsHangingIsHighCentred) {
  // A 0.3 x 0.4 m pillar 0.145 m high under the belly: the body (0.135 m of ground
  // clearance) is pushed up onto it at the start and rests there; the wheels touch the
  // ground in droop but their springs, past free length, carry nothing.
  class Pillar final : public Surface {
   public:
    double height(double x, double y) const override {
      return std::fabs(x - 6.0) <= 0.15 && std::fabs(y - 6.0) <= 0.2 ? 0.145 : 0.0;
    }
    Eigen::Vector2d gradient(double, double) const override { return {0.0, 0.0}; }
  };
  const World w = world_from(Pillar(), 12.0, 0.05);
  Simulation sim(w, scout(), SimConfig{}, {6.0, 6.0, 0.0});
  sim.run_until(5.0);
  ASSERT_TRUE(sim.event().has_value());
  EXPECT_EQ(sim.event()->status, SimStatus::kHighCentred) << sim.event()->detail;
  EXPECT_NE(sim.event()->detail.find("wheels off the ground for 1.00 s"), std::string::npos) << sim.event()->detail;
}

TEST(SimEvents, PushingUpAFaceTooSlipperyToClimbIsStuck) {
  // 10 deg of ice-like ground (mu 0.1 < tan 10 deg = 0.18): the robot gets its front
  // wheels onto the face, then its wheels spin where it stands.
  World w = with_mu(world_from(Profile([](double x) { return std::max(0.0, (x - 10.0) * std::tan(10.0 * M_PI / 180)); }), 20.0), 0.1);
  SimConfig cfg;
  cfg.stuck_window_s = 3.0;
  const auto e = drive_into(w, 9.0, 0.5, 30.0, cfg);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->status, SimStatus::kStuck) << e->detail;
  EXPECT_GT(e->time, 3.0);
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
