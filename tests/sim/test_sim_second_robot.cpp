// The second robot (Clearpath Husky A200, read from worlds/robots/husky.yaml and the
// URDF it names) in the simulator: its static tip-over angles against the rigid
// formulas atan((track / 2) / h) and atan((wheelbase / 2) / h), found as in
// test_sim_drive.cpp by bisecting the slope on which it tips at rest; the URDF's inertia
// tensor in the chassis, and a tensor with products of inertia in a principal frame that
// turns neither the body nor the wheels.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "sim_test_util.hpp"

namespace capbench::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

RobotSpec husky() { return load_robot(std::string(CAPBENCH_SOURCE_DIR) + "/worlds/robots/husky.yaml"); }

// Spawned at rest on a plane of `deg` degrees, heading `yaw` relative to uphill. The
// Husky's centre of mass is low (tip angles of 54-56 deg), so the ground grips harder
// than in the Scout's test (mu 2.5 > tan 56 deg = 1.48): it tips rather than slides. The
// tilt limit of the tip-over event is raised above the slopes tried, so that only a
// robot that rolls over counts.
bool tips(const RobotSpec& r, double deg, double yaw) {
  const World w = with_mu(slope_world(deg), 2.5);
  SimConfig cfg = config_hz(1000.0);
  cfg.tip_angle_deg = 80.0;
  Simulation sim(w, r, cfg, {10.0, 10.0, yaw});
  sim.run_until(4.0);
  return sim.status() == SimStatus::kTippedOver;
}

double tip_angle_deg(const RobotSpec& r, double yaw) {
  double lo = 40.0, hi = 70.0;
  EXPECT_FALSE(tips(r, lo, yaw));
  EXPECT_TRUE(tips(r, hi, yaw));
  while (hi - lo > 0.1) {
    const double mid = (lo + hi) / 2;
    (tips(r, mid, yaw) ? hi : lo) = mid;
  }
  return (lo + hi) / 2;
}

// The chassis frame's rotation in the world from a state's ZYX Euler angles.
Eigen::Matrix3d attitude(const SimState& s) {
  return (Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(s.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(s.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// ixx, iyy, izz, ixy, ixz, iyz as a matrix.
Eigen::Matrix3d tensor(const std::array<double, 6>& i) {
  Eigen::Matrix3d t;
  t << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
  return t;
}

// Relative difference of two tensors (Frobenius norm).
double relative_error(const Eigen::Matrix3d& got, const Eigen::Matrix3d& want) { return (got - want).norm() / want.norm(); }

// Bullet integrates the Husky's chassis with the URDF's inertia tensor, not a box's: on a
// 20 deg slope at a 0.5 rad heading, the body's tensor in the world is the URDF's turned
// by the attitude the simulator reports.
TEST(SimSecondRobot, HuskyChassisHasTheUrdfInertia) {
  const RobotSpec r = husky();
  ASSERT_STREQ(r.inertia_source(), "urdf");
  // By hand from husky.urdf: the 39.452 kg chassis box, diag(1.29416, 3.44449, 4.29416)
  // at z 0.064, and four 2.637 kg wheels, diag(0.020841, 0.035940, 0.020841) at (+-0.256,
  // +-0.2775, 0.0351), about the robot's centre of mass at z 0.057903256 (parallel axes);
  // no products of inertia (the robot is symmetric).
  const Eigen::Matrix3d urdf = Eigen::Vector3d(2.19673720571, 4.28647500871, 5.881059653).asDiagonal();
  EXPECT_LT(relative_error(tensor(r.chassis_inertia()), urdf), 1e-9);
  // The box the simulator took before (2.501, 4.720, 5.949) is 12 % off in ixx.
  RobotSpec box = r;
  box.inertia.clear();
  EXPECT_STREQ(box.inertia_source(), "box");
  EXPECT_GT(box.chassis_inertia()[0] / urdf(0, 0), 1.1);

  Simulation sim(with_mu(slope_world(20.0), 0.9), r, config_hz(1000.0), {10.0, 10.0, 0.5});
  sim.run_until(1.0);
  ASSERT_FALSE(sim.event().has_value()) << sim.event()->detail;
  const SimState st = sim.state();
  EXPECT_GT(std::fabs(st.pitch), 0.1);  // the world frame is not the chassis frame
  const Eigen::Matrix3d R = attitude(st);
  EXPECT_LT(relative_error(sim.chassis_inertia_world(), R * urdf * R.transpose()), 1e-5);
}

// A tensor with products of inertia: Bullet integrates a diagonal one in the rigid body's
// frame, which is then the tensor's principal frame, turned from the chassis frame. The
// body box, the wheels and what the robot reports must stay in the chassis frame: the
// Husky with its tensor turned by 25 deg about z and 15 deg about x stands where the
// plain Husky stands, level, drives where it drives, and its world tensor is the full one.
TEST(SimSecondRobot, ProductsOfInertiaTurnNeitherTheBodyNorTheWheels) {
  const RobotSpec plain = husky();
  RobotSpec turned = plain;
  const Eigen::Matrix3d q = (Eigen::AngleAxisd(25.0 * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(15.0 * kDeg, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Matrix3d t = q * tensor(plain.chassis_inertia()) * q.transpose();
  turned.inertia = {t(0, 0), t(1, 1), t(2, 2), t(0, 1), t(0, 2), t(1, 2)};
  ASSERT_GT(std::fabs(t(0, 1)), 0.5);  // products of inertia indeed

  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  const Pose2 start{10.0, 15.0, 0.3};
  Simulation a(flat, plain, config_hz(1000.0), start), b(flat, turned, config_hz(1000.0), start);
  // Spawned in the same pose (to float rounding of the turned frame).
  const SimState a0 = a.state(), b0 = b.state();
  const std::pair<double, double> spawn[] = {{b0.pose.x, a0.pose.x}, {b0.pose.y, a0.pose.y}, {b0.z, a0.z},
                                             {b0.roll, a0.roll},       {b0.pitch, a0.pitch},   {b0.yaw, a0.yaw}};
  for (const auto& [got, want] : spawn) EXPECT_NEAR(got, want, 1e-5);
  a.run_until(2.0);
  b.run_until(2.0);
  SimState sa = a.state(), sb = b.state();
  EXPECT_NEAR(sb.roll, 0.0, 1e-3);
  EXPECT_NEAR(sb.pitch, 0.0, 1e-3);
  EXPECT_NEAR(sb.yaw, start.yaw, 1e-3);
  EXPECT_NEAR(sb.z, sa.z, 1e-4);
  EXPECT_NEAR(sb.pose.x, sa.pose.x, 1e-3);
  EXPECT_NEAR(sb.pose.y, sa.pose.y, 1e-3);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(sb.wheel_contact[k]) << k;
  const Eigen::Matrix3d R = attitude(sb);
  EXPECT_LT(relative_error(b.chassis_inertia_world(), R * t * R.transpose()), 1e-5);
  // The body box: a trunk 5 cm ahead of the front right corner stays clear (a box turned
  // with the principal frame would put that corner 4.5 cm into it).
  {
    World w = flat;
    const double c = std::cos(start.yaw), s = std::sin(start.yaw);
    const double fx = plain.body_length / 2 + 0.05 + 0.1, fy = -0.094;
    w.trees.push_back(Tree{start.x + c * fx - s * fy, start.y + s * fx + c * fy, 0.1, 2.0, ""});
    for (const RobotSpec* r : std::array<const RobotSpec*, 2>{&plain, &turned}) {
      Simulation sim(w, *r, config_hz(1000.0), start);
      sim.run_until(1.0);
      EXPECT_FALSE(sim.event().has_value()) << sim.event()->detail;
    }
  }

  for (Simulation* s : {&a, &b}) {
    s->set_command(0.5, 0.0);
    s->run_until(7.0);
  }
  sa = a.state();
  sb = b.state();
  ASSERT_FALSE(b.event().has_value()) << b.event()->detail;
  EXPECT_GT(std::hypot(sb.pose.x - start.x, sb.pose.y - start.y), 2.0);
  EXPECT_NEAR(sb.yaw, sa.yaw, 0.5 * kDeg);
  EXPECT_NEAR(sb.pose.x, sa.pose.x, 0.02);
  EXPECT_NEAR(sb.pose.y, sa.pose.y, 0.02);
  std::printf("turned principal frame after 5 s at 0.5 m/s: %.2e m, %.2e m, %.2e deg from the plain Husky\n",
              sb.pose.x - sa.pose.x, sb.pose.y - sa.pose.y, (sb.yaw - sa.yaw) / kDeg);
}

TEST(SimSecondRobot, HuskyRollTipAngleWithinTwoDegreesOfStatic) {
  const RobotSpec r = husky();
  const double rigid = std::atan((r.track / 2) / r.com_height) / kDeg;
  const double left = tip_angle_deg(r, M_PI / 2), right = tip_angle_deg(r, -M_PI / 2);
  EXPECT_NEAR(left, rigid, 2.0);
  EXPECT_NEAR(right, rigid, 2.0);
  EXPECT_LT(left, rigid + 0.2);  // the sprung robot leans towards the edge, never away
  std::printf("Husky lateral tip angle: %.2f deg left side up, %.2f deg right side up (rigid %.2f)\n", left, right,
              rigid);
}

TEST(SimSecondRobot, HuskyPitchTipAngleWithinTwoDegreesOfStatic) {
  const RobotSpec r = husky();
  const double rigid = std::atan((r.wheelbase / 2) / r.com_height) / kDeg;
  const double up = tip_angle_deg(r, 0.0), down = tip_angle_deg(r, M_PI);
  EXPECT_NEAR(up, rigid, 2.0);
  EXPECT_NEAR(down, rigid, 2.0);
  std::printf("Husky longitudinal tip angle: %.2f deg nose up, %.2f deg nose down (rigid %.2f)\n", up, down, rigid);
}

// The Husky holds its position on the manual's 30 deg traversal grade (on ground of mu
// 0.9, AgileX's Gazebo value for the Scout), side on and nose up, its centre of mass at
// the URDF's height; and it drives at its commanded speed.
TEST(SimSecondRobot, HuskyHoldsOnThirtyDegreesAndDrives) {
  const RobotSpec r = husky();
  for (double yaw : {0.0, M_PI / 2}) {
    const World w = with_mu(slope_world(30.0), 0.9);
    Simulation sim(w, r, config_hz(1000.0), {10.0, 10.0, yaw});
    const SimState a = sim.state();
    sim.set_command(0.0, 0.0);
    sim.run_until(5.0);
    const SimState b = sim.state();
    ASSERT_FALSE(sim.event().has_value()) << sim.event()->detail;
    EXPECT_LT(std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y), 0.05) << "yaw " << yaw;
    // At rest the centre of mass sits com_height above the ground along the normal.
    EXPECT_NEAR(b.z - w.ground.height(b.pose.x, b.pose.y), r.com_height / std::cos(30.0 * kDeg), 0.03);
  }
  const World flat = world_from(TiltedPlane(0.0, 0.0), 30.0);
  Simulation sim(flat, r, config_hz(1000.0), {4.0, 15.0, 0.0});
  sim.set_command(0.8, 0.0);
  sim.run_until(4.0);
  const SimState a = sim.state();
  sim.run_until(10.0);
  const SimState b = sim.state();
  ASSERT_FALSE(sim.event().has_value()) << sim.event()->detail;
  EXPECT_NEAR((b.pose.x - a.pose.x) / 6.0, 0.8, 0.03 * 0.8);
  EXPECT_NEAR(b.pose.y, a.pose.y, 0.05);
}

}  // namespace
}  // namespace capbench::testing
