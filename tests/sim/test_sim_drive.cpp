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

// The wheels are mixed as a differential drive's (v -/+ omega * track / 2), and a
// skid-steer robot under-turns: with every tyre sliding at the same friction, the yaw
// moments balance at b^2 / (a^2 + b^2) of the commanded rate (0.578 for the Scout's
// half wheelbase a and half track b). The tracker closes the gap, not the motors.
TEST(SimDrive, PivotUnderTurnsAsSkidSteerTheoryPredicts) {
  const RobotSpec robot = scout();
  const Rates r = pivot(1000.0, robot);
  const double a = robot.wheelbase / 2, b = robot.track / 2;
  const double theory = b * b / (a * a + b * b);
  EXPECT_NEAR(r.omega / 0.5, theory, 0.05);
  EXPECT_NEAR(r.v, 0.0, 0.02);
  std::printf("pivot 0.5 rad/s at 1 kHz: %.4f rad/s (%.3f of the command; theory %.3f), speed %.5f m/s\n", r.omega,
              r.omega / 0.5, theory, r.v);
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
// The ground grips (mu 1.5) so that the robot tips rather than slides.
bool tips(double deg, double yaw) {
  const World w = with_mu(slope_world(deg), 1.5);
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

// The sprung robot tips a little before the rigid one of the static formula: on its
// downhill wheels alone each spring is compressed twice its static sag while the uphill
// ones are at rest length, and the tyres' stick springs let the body shift downhill by
// up to friction_stick_length; both lean it towards the edge [deg].
double sprung_tip_angle_deg(double half_span, const RobotSpec& r) {
  const double sag = 9.81 / (4.0 * r.sim.suspension_stiffness);
  return (std::atan(half_span / r.com_height) - std::atan(sag / half_span) -
          std::atan(r.sim.friction_stick_length / r.com_height)) /
         kDeg;
}

TEST(SimTipOver, LateralAngleMatchesStaticStability) {
  const RobotSpec r = scout();
  const double rigid = std::atan((r.track / 2) / r.com_height) / kDeg, sprung = sprung_tip_angle_deg(r.track / 2, r);
  const double found = tip_angle_deg(M_PI / 2);  // side on to the slope
  EXPECT_NEAR(found, sprung, 1.5);
  EXPECT_LT(found, rigid);
  std::printf("lateral tip angle: %.2f deg (rigid %.2f, sprung %.2f)\n", found, rigid, sprung);
}

TEST(SimTipOver, LongitudinalAngleMatchesStaticStability) {
  const RobotSpec r = scout();
  const double rigid = std::atan((r.wheelbase / 2) / r.com_height) / kDeg;
  const double sprung = sprung_tip_angle_deg(r.wheelbase / 2, r);
  const double up = tip_angle_deg(0.0), down = tip_angle_deg(M_PI);
  EXPECT_NEAR(up, sprung, 1.5);
  EXPECT_NEAR(down, sprung, 1.5);
  std::printf("longitudinal tip angle: %.2f deg nose up, %.2f deg nose down (rigid %.2f, sprung %.2f)\n", up, down,
              rigid, sprung);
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
