// Datasheet-style checks of the simulated Scout: speed and turn-rate tracking, step
// independence, static tip-over angles, holding on a slope, determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"

namespace capbench::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Rates {
  double v, omega;
};

// Mean forward speed and yaw rate over [t0, t1] from the pose history, not from
// the velocity the simulator reports.
Rates measure(Simulation& sim, double v, double omega, double t0, double t1) {
  sim.set_command(v, omega);
  sim.run_until(t0);
  const SimState a = sim.state();
  double yaw = 0.0, last = a.yaw, along = 0.0;
  double px = a.pose.x, py = a.pose.y;
  while (sim.time() < t1 - 1e-9 && !sim.event()) {
    sim.step();
    const SimState s = sim.state();
    yaw += wrap_angle(s.yaw - last);
    last = s.yaw;
    along += (s.pose.x - px) * std::cos(s.yaw) + (s.pose.y - py) * std::sin(s.yaw);
    px = s.pose.x;
    py = s.pose.y;
  }
  EXPECT_FALSE(sim.event().has_value()) << sim.event()->detail;
  return {along / (t1 - t0), yaw / (t1 - t0)};
}

Rates straight(double hz, const RobotSpec& r) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  Simulation sim(flat, r, config_hz(hz), {4.0, 15.0, 0.0});
  return measure(sim, 0.8, 0.0, 4.0, 10.0);
}

Rates pivot(double hz, const RobotSpec& r) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 20.0);
  Simulation sim(flat, r, config_hz(hz), {10.0, 10.0, 0.3});
  return measure(sim, 0.0, 0.5, 4.0, 10.0);
}

TEST(SimDrive, FlatGroundSpeedWithinThreePercent) {
  const Rates r = straight(1000.0, scout());
  EXPECT_NEAR(r.v, 0.8, 0.03 * 0.8);
  EXPECT_NEAR(r.omega, 0.0, 0.01);
  std::printf("straight 0.8 m/s at 1 kHz: %.4f m/s, yaw rate %.5f rad/s\n", r.v, r.omega);
}

TEST(SimDrive, PivotTurnWithinFivePercent) {
  const Rates r = pivot(1000.0, scout());
  EXPECT_NEAR(r.omega, 0.5, 0.05 * 0.5);
  EXPECT_NEAR(r.v, 0.0, 0.02);
  std::printf("pivot 0.5 rad/s at 1 kHz: %.4f rad/s, speed %.5f m/s\n", r.omega, r.v);
}

TEST(SimDrive, ResponseIndependentOfPhysicsStep) {
  const RobotSpec r = scout();
  const Rates s240 = straight(240.0, r), s1k = straight(1000.0, r);
  const Rates p240 = pivot(240.0, r), p1k = pivot(1000.0, r);
  EXPECT_NEAR(s240.v, s1k.v, 0.05 * s1k.v);
  EXPECT_NEAR(p240.omega, p1k.omega, 0.05 * p1k.omega);
  std::printf("240 Hz vs 1 kHz: straight %.4f vs %.4f m/s, pivot %.4f vs %.4f rad/s\n", s240.v, s1k.v, p240.omega,
              p1k.omega);
}

// Without the gyro trim the turn rate is what the friction model alone makes of the
// wheel speeds; it must not depend on the step either (the stock model's does).
TEST(SimDrive, OpenLoopTurnRateIndependentOfPhysicsStep) {
  RobotSpec r = scout();
  r.sim.yaw_rate_gain = 0.0;
  const Rates p240 = pivot(240.0, r), p1k = pivot(1000.0, r), p2k = pivot(2000.0, r);
  EXPECT_NEAR(p240.omega, p1k.omega, 0.05 * p1k.omega);
  EXPECT_NEAR(p2k.omega, p1k.omega, 0.05 * p1k.omega);
  EXPECT_GT(p1k.omega, 0.3);  // the derived turn factor gets most of the way there
  std::printf("open-loop pivot 0.5 rad/s: %.4f (240 Hz) %.4f (1 kHz) %.4f (2 kHz) rad/s\n", p240.omega, p1k.omega,
              p2k.omega);
}

TEST(SimDrive, AccelerationLimited) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  const RobotSpec r = scout();
  Simulation sim(flat, r, config_hz(1000.0), {4.0, 15.0, 0.0});
  sim.set_command(1.5, 0.0);
  sim.run_until(0.5);
  // 0.5 s at max_accel, minus the wheel loop's lag: never faster than the ramp.
  EXPECT_LE(sim.state().v, r.max_accel * 0.5 + 0.02);
  EXPECT_GT(sim.state().v, 0.3 * r.max_accel * 0.5);
}

// Spawned at rest on a plane of `deg` degrees, heading `yaw` relative to uphill.
bool tips(double deg, double yaw) {
  const World w = slope_world(deg);
  Simulation sim(w, scout(), config_hz(1000.0), {10.0, 10.0, yaw});
  sim.run_until(4.0);
  return sim.status() == SimStatus::kTippedOver;
}

double tip_angle_deg(double yaw) {
  double lo = 25.0, hi = 50.0;
  EXPECT_FALSE(tips(lo, yaw));
  EXPECT_TRUE(tips(hi, yaw));
  while (hi - lo > 0.1) {
    const double mid = (lo + hi) / 2;
    (tips(mid, yaw) ? hi : lo) = mid;
  }
  return (lo + hi) / 2;
}

TEST(SimTipOver, LateralAngleMatchesStaticStability) {
  const RobotSpec r = scout();
  const double expected = std::atan((r.track / 2) / r.com_height) / kDeg;
  const double found = tip_angle_deg(M_PI / 2);  // side on to the slope
  EXPECT_NEAR(found, expected, 2.0);
  std::printf("lateral tip angle: %.2f deg (analytic %.2f)\n", found, expected);
}

TEST(SimTipOver, LongitudinalAngleMatchesStaticStability) {
  const RobotSpec r = scout();
  const double expected = std::atan((r.wheelbase / 2) / r.com_height) / kDeg;
  const double up = tip_angle_deg(0.0), down = tip_angle_deg(M_PI);
  EXPECT_NEAR(up, expected, 2.0);
  EXPECT_NEAR(down, expected, 2.0);
  std::printf("longitudinal tip angle: %.2f deg nose up, %.2f deg nose down (analytic %.2f)\n", up, down, expected);
}

TEST(SimTipOver, ThirtyDegreeSideSlopeHoldsFortyFiveTips) {
  EXPECT_FALSE(tips(30.0, M_PI / 2));
  EXPECT_FALSE(tips(30.0, -M_PI / 2));
  EXPECT_TRUE(tips(45.0, M_PI / 2));
  EXPECT_TRUE(tips(45.0, -M_PI / 2));
}

TEST(SimHold, ZeroCommandOnTwentyDegreesDriftsUnderFiveCentimetres) {
  const World w = slope_world(20.0);
  for (double yaw : {0.0, M_PI / 2, M_PI, 0.8}) {
    Simulation sim(w, scout(), config_hz(1000.0), {10.0, 10.0, yaw});
    const SimState a = sim.state();
    sim.set_command(0.0, 0.0);
    sim.run_until(10.0);
    const SimState b = sim.state();
    ASSERT_FALSE(sim.event().has_value()) << sim.event()->detail;
    const double drift = std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y);
    EXPECT_LT(drift, 0.05) << "yaw " << yaw;
    std::printf("20 deg slope, heading %.2f rad: drift %.4f m in 10 s\n", yaw, drift);
  }
}

TEST(SimHold, StopsAfterDrivingOnSlope) {
  const World w = slope_world(15.0);
  Simulation sim(w, scout(), config_hz(1000.0), {8.0, 10.0, 0.0});
  sim.set_command(0.5, 0.0);
  sim.run_until(3.0);
  EXPECT_GT(sim.state().pose.x, 8.5);  // it climbs
  sim.set_command(0.0, 0.0);
  sim.run_until(5.0);
  const SimState a = sim.state();
  sim.run_until(10.0);
  const SimState b = sim.state();
  EXPECT_LT(std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y), 0.02);
}

TEST(SimDrive, SameInputsSameStateBitwise) {
  const World w = world_from(Waves(), 20.0);
  auto run = [&] {
    Simulation sim(w, scout(), config_hz(1000.0), {5.0, 10.0, 0.2});
    sim.set_command(0.7, 0.2);
    sim.run_until(4.0);
    sim.set_command(0.4, -0.4);
    sim.run_until(6.0);
    return sim.state();
  };
  const SimState a = run(), b = run();
  EXPECT_EQ(a.pose.x, b.pose.x);
  EXPECT_EQ(a.pose.y, b.pose.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.roll, b.roll);
  EXPECT_EQ(a.yaw, b.yaw);
}

TEST(SimDrive, StepAdvancesExactlyOnePhysicsStep) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 10.0);
  Simulation sim(flat, scout(), config_hz(400.0), {5.0, 5.0, 0.0});
  EXPECT_EQ(sim.time(), 0.0);
  sim.step();
  EXPECT_DOUBLE_EQ(sim.time(), 1.0 / 400.0);
  for (int k = 0; k < 399; ++k) sim.step();
  EXPECT_DOUBLE_EQ(sim.time(), 1.0);
}

TEST(SimDrive, RestsLevelOnFlatGroundWithAllWheelsDown) {
  const World flat = world_from(TiltedPlane(0.0, 0.0, 1.0), 10.0);
  const RobotSpec r = scout();
  Simulation sim(flat, r, config_hz(1000.0), {5.0, 5.0, 1.0});
  sim.run_until(2.0);
  const SimState s = sim.state();
  EXPECT_NEAR(s.z, 1.0 + r.com_height, 0.005);
  EXPECT_NEAR(s.roll, 0.0, 1e-3);
  EXPECT_NEAR(s.pitch, 0.0, 1e-3);
  EXPECT_NEAR(s.yaw, 1.0, 1e-3);
  for (bool c : s.wheel_contact) EXPECT_TRUE(c);
  EXPECT_EQ(sim.status(), SimStatus::kRunning);
}

}  // namespace
}  // namespace capbench::testing
