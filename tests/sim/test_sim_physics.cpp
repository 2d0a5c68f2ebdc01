// Closed-form and measured checks of the drive, the tyres and the motors: sliding
// against friction, arcs on flat ground and across slopes, slip under drawbar pull,
// the torque limit on a climb, and independence of the physics step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim_test_util.hpp"

namespace capbench::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Spawned at rest on a plane of `deg` degrees on ground of friction `mu`, heading `yaw`
// relative to uphill, held at zero command for `seconds`: the distance it moved.
struct Hold {
  double drift;
  SimStatus status;
};
Hold hold(double deg, double mu, double yaw, double seconds) {
  const World w = with_mu(slope_world(deg, 40.0), mu);
  Simulation sim(w, scout(), config_hz(1000.0), {20.0, 20.0, yaw});
  const SimState a = sim.state();
  sim.run_until(seconds);
  const SimState b = sim.state();
  return {std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y), sim.status()};
}

TEST(SimFriction, HoldsBelowAtanMuAndSlidesAbove) {
  // mu 0.6: atan(mu) = 31.0 deg, below both tip angles (35.4 deg pitch, 39.8 deg roll).
  for (double yaw : {0.0, M_PI / 2}) {
    const Hold held = hold(28.0, 0.6, yaw, 5.0), slid = hold(34.0, 0.6, yaw, 3.0);
    EXPECT_LT(held.drift, 0.02) << "yaw " << yaw;
    EXPECT_EQ(held.status, SimStatus::kRunning);
    // Coulomb sliding: a = g (sin 34 - 0.6 cos 34) = 0.61 m/s^2, 2.7 m in 3 s.
    EXPECT_GT(slid.drift, 1.0) << "yaw " << yaw;
    EXPECT_EQ(slid.status, SimStatus::kRunning) << "it slides, it does not tip";
    std::printf("mu 0.6, heading %.2f: 28 deg drift %.4f m in 5 s, 34 deg %.2f m in 3 s\n", yaw, held.drift, slid.drift);
  }
}

TEST(SimFriction, SlidesBeforeItTipsWhenMuIsBelowTheTipRatio) {
  // 42 deg side-on is past the roll tip angle (39.8 deg): on ground of mu 0.6 < b/h =
  // 0.83 the robot slides sideways with all wheels down; on ground that grips it tips.
  const Hold slippery = hold(42.0, 0.6, M_PI / 2, 2.0), grippy = hold(42.0, 1.5, M_PI / 2, 4.0);
  EXPECT_EQ(slippery.status, SimStatus::kRunning);
  EXPECT_GT(slippery.drift, 1.0);
  EXPECT_EQ(grippy.status, SimStatus::kTippedOver);
}

// Mean and extremes of the body speed over [t0, t1] while driving (v, omega).
struct Speed {
  double mean = 0.0, min = 1e9, max = -1e9;
  bool all_wheels_down = true;
};
Speed speed(Simulation& sim, double v, double omega, double t0, double t1) {
  sim.set_command(v, omega);
  sim.run_until(t0);
  Speed s;
  int n = 0;
  while (sim.time() < t1 - 1e-9 && !sim.event()) {
    sim.step();
    const SimState st = sim.state();
    s.mean += st.v;
    s.min = std::min(s.min, st.v);
    s.max = std::max(s.max, st.v);
    for (bool c : st.wheel_contact) s.all_wheels_down = s.all_wheels_down && c;
    ++n;
  }
  EXPECT_FALSE(sim.event().has_value()) << sim.event()->detail;
  s.mean /= std::max(1, n);
  return s;
}

TEST(SimDrive, ArcOnFlatGroundKeepsEveryWheelDownAndTheSpeed) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  Simulation sim(flat, scout(), config_hz(1000.0), {15.0, 12.0, 0.0});
  const Speed s = speed(sim, 0.8, 1.0, 3.0, 9.0);
  EXPECT_TRUE(s.all_wheels_down);
  EXPECT_GT(s.min, 0.8 * 0.95);
  EXPECT_LT(s.max, 0.8 * 1.05);
  std::printf("arc 0.8 m/s, 1 rad/s on flat ground: speed %.4f-%.4f m/s (mean %.4f), wheels down %d\n", s.min, s.max,
              s.mean, int(s.all_wheels_down));
}

TEST(SimDrive, ArcAcrossAThirtyDegreeSlopeHoldsTheCommandedSpeed) {
  // On ground that holds the slope (mu 0.9), side-on with uphill to the left.
  const World w = with_mu(slope_world(30.0, 40.0), 0.9);
  for (double omega : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
    Simulation sim(w, scout(), config_hz(1000.0), {20.0, 20.0, -M_PI / 2});
    const Speed s = speed(sim, 0.6, omega, 3.0, 6.0);
    EXPECT_NEAR(s.mean, 0.6, 0.06) << "omega " << omega;
    EXPECT_LT(s.max, 0.6 * 1.1) << "omega " << omega;
    std::printf("30 deg side-on, 0.6 m/s, omega %+.2f: speed %.3f-%.3f m/s (mean %.3f)\n", omega, s.min, s.max, s.mean);
  }
}

// Longitudinal slip 1 - v / v_wheel when climbing straight at 0.5 m/s.
double climbing_slip(double deg) {
  const World w = with_mu(slope_world(deg, 40.0), 0.9);
  Simulation sim(w, scout(), config_hz(1000.0), {14.0, 20.0, 0.0});
  return 1.0 - speed(sim, 0.5, 0.0, 4.0, 8.0).mean / 0.5;
}

TEST(SimTyre, SteadySlipGrowsWithDrawbarPull) {
  const double s0 = climbing_slip(0.0), s10 = climbing_slip(10.0), s20 = climbing_slip(20.0),
               s30 = climbing_slip(30.0);
  EXPECT_NEAR(s0, 0.0, 0.002);
  EXPECT_GT(s10, s0 + 0.002);
  EXPECT_GT(s20, s10 + 0.002);
  EXPECT_GT(s30, s20 + 0.002);
  EXPECT_LT(s30, 0.2);
  std::printf("steady slip climbing at 0.5 m/s: 0 deg %.4f, 10 deg %.4f, 20 deg %.4f, 30 deg %.4f\n", s0, s10, s20, s30);
}

TEST(SimTyre, SlipAngleAcrossASlope) {
  // Straight across 20 deg: the tyres carry m g sin 20 sideways, so they creep downhill
  // at a small steady slip angle (zero before the tyres relaxed).
  const World w = with_mu(slope_world(20.0, 40.0), 0.9);
  Simulation sim(w, scout(), config_hz(1000.0), {20.0, 20.0, -M_PI / 2});
  sim.set_command(0.5, 0.0);
  sim.run_until(2.0);
  const SimState a = sim.state();
  sim.run_until(6.0);
  const SimState b = sim.state();
  ASSERT_FALSE(sim.event().has_value());
  const double downhill = (a.pose.x - b.pose.x) / 4.0;  // uphill is +x
  EXPECT_GT(downhill, 0.001);
  EXPECT_LT(downhill, 0.05);
  std::printf("20 deg side-on at 0.5 m/s: downhill creep %.4f m/s (slip angle %.2f deg)\n", downhill,
              std::atan2(downhill, 0.5) / kDeg);
}

// Distance climbed in 6 s from rest at a 0.8 m/s command.
double climbed(double deg, const RobotSpec& robot) {
  const World w = with_mu(slope_world(deg, 40.0), 1.2);
  Simulation sim(w, robot, config_hz(1000.0), {16.0, 20.0, 0.0});
  const SimState a = sim.state();
  sim.set_command(0.8, 0.0);
  sim.run_until(6.0);
  EXPECT_FALSE(sim.event().has_value()) << deg << " deg: " << sim.event()->detail;
  return (sim.state().pose.x - a.pose.x) / std::cos(deg * kDeg);
}

TEST(SimMotor, ClimbStopsWhereTheTorqueLimitBinds) {
  // 10 N m per wheel: 4 x 10 / 0.165 = 242 N, which holds m g sin(theta) up to 23.5 deg.
  RobotSpec weak = scout();
  weak.sim.wheel_peak_torque = 10.0;
  const double limit = std::asin(4 * 10.0 / weak.wheel_radius / (weak.total_mass() * 9.81)) / kDeg;
  const double below = climbed(limit - 3.0, weak), above = climbed(limit + 3.0, weak);
  EXPECT_GT(below, 3.0);
  EXPECT_LT(above, 0.0);  // the motors cannot hold it: it rolls back
  EXPECT_GT(climbed(limit + 3.0, scout()), 3.0);  // the Scout's own motors climb it
  std::printf("torque limit at %.1f deg: %.2f m climbed 3 deg below, %.2f m 3 deg above\n", limit, below, above);
}

TEST(SimDrive, IndependentOfThePhysicsStep) {
  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  const World slope = with_mu(slope_world(20.0, 40.0), 0.9);
  double ref_arc = 0.0, ref_climb = 0.0;
  for (double hz : {1000.0, 500.0, 2000.0}) {
    Simulation arc(flat, scout(), config_hz(hz), {15.0, 12.0, 0.0});
    Simulation climb(slope, scout(), config_hz(hz), {14.0, 20.0, 0.0});
    const double a = speed(arc, 0.8, 0.5, 3.0, 8.0).mean, c = speed(climb, 0.5, 0.0, 4.0, 8.0).mean;
    if (hz == 1000.0) {
      ref_arc = a;
      ref_climb = c;
    }
    EXPECT_NEAR(a, ref_arc, 0.01 * ref_arc) << hz << " Hz";
    EXPECT_NEAR(c, ref_climb, 0.01 * ref_climb) << hz << " Hz";
    std::printf("%4.0f Hz: arc %.4f m/s, 20 deg climb %.4f m/s\n", hz, a, c);
  }
}

}  // namespace
}  // namespace capbench::testing
