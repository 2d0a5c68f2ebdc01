#include "capbench/worlds/robot.hpp"

#include <cmath>

#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

double RobotSpec::roll_tip_angle() const { return std::atan2(track / 2, com_height); }
double RobotSpec::pitch_tip_angle() const { return std::atan2(wheelbase / 2, com_height); }

// Every parameter within the range of ground robots that a Bullet raycast vehicle can
// stand for: a 1e300 kg robot loads but never moves, a 1e36 m track makes the tip
// angles exactly 90 deg in double precision.
void RobotSpec::fields(settings::Visitor& v) {
  using settings::closed;
  v.text("name", name, settings::described("robot name"));
  v.number("body_length", body_length, closed("m", 0.05, 20, "body box length"));
  v.number("body_width", body_width, closed("m", 0.05, 20, "body box width"));
  v.number("body_height", body_height, closed("m", 0.02, 20, "body box height"));
  v.number("wheelbase", wheelbase, closed("m", 0.05, 20, "front to rear axle"));
  v.number("track", track, closed("m", 0.05, 20, "left to right wheel centre"));
  v.number("wheel_radius", wheel_radius, closed("m", 0.01, 5, "wheel radius"));
  v.number("wheel_width", wheel_width, closed("m", 0.005, 5, "wheel width"));
  v.number("ground_clearance", ground_clearance, closed("m", 0.001, 5, "underside of the body above flat ground"));
  v.number("mass", mass, closed("kg", 1, 1e4, "mass of the robot"));
  v.number("payload", payload, closed("kg", 0, 1e4, "added mass"));
  v.number("com_height", com_height, closed("m", 0.01, 20, "centre of mass above the ground contact plane"));
  v.number("max_speed", max_speed, closed("m/s", 0.01, 50, "drive speed limit"));
  v.number("max_yaw_rate", max_yaw_rate, closed("rad/s", 0.01, 50, "drive yaw-rate limit"));
  v.number("max_accel", max_accel, closed("m/s^2", 0.01, 100, "acceleration limit of the drive"));
  v.number("max_yaw_accel", max_yaw_accel, closed("rad/s^2", 0.01, 200, "yaw acceleration limit of the drive"));
  v.group("sim", [this](settings::Visitor& q) {
    Sim& m = sim;
    q.number("suspension_stiffness", m.suspension_stiffness,
             closed("1/s^2", 1, 1e6, "force per wheel = k * compression * total mass"));
    q.number("suspension_damping", m.suspension_damping, closed("", 0.01, 1e4, "relaxation damping"));
    q.number("suspension_compression", m.suspension_compression, closed("", 0.01, 1e4, "compression damping"));
    q.number("suspension_rest_length", m.suspension_rest_length, closed("m", 0.001, 5, "suspension rest length"));
    q.number("max_suspension_travel", m.max_suspension_travel, closed("m", 0.001, 5, "suspension travel"));
    q.number("friction_stick_length", m.friction_stick_length,
             closed("m", 1e-5, 1, "tyre deflection at which static friction saturates"));
    q.number("friction_damping_ratio", m.friction_damping_ratio, closed("", 0.01, 10, "of the tyre's stick spring"));
    q.number("tyre_relaxation_length", m.tyre_relaxation_length,
             closed("m", 1e-3, 10, "rolling distance over which the tyre deflection decays"));
    q.number("drive_time_constant", m.drive_time_constant, closed("s", 1e-4, 10, "wheel speed loop"));
    q.number("max_wheel_speed", m.max_wheel_speed, closed("m/s", 0.01, 50, "wheel surface speed limit"));
    q.number("track_factor", m.track_factor,
             closed("", 1, 3, "wheel speeds v -/+ track_factor * omega * track / 2 (1: plain differential mixing)"));
    q.number("wheel_peak_torque", m.wheel_peak_torque, closed("N m", 0.01, 1e5, "motor torque limit at each wheel"));
    q.number("wheel_peak_power", m.wheel_peak_power, closed("W", 0.01, 1e6, "motor power limit of each wheel"));
  });
}

RobotSpec load_robot(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  RobotSpec s = read_robot(YamlReader(root, path));
  s.file = path;
  return s;
}

RobotSpec read_robot(const YamlReader& r) {
  RobotSpec s;
  settings::read_yaml(r, settings::of(s));
  r.finish();
  if (s.com_height <= s.wheel_radius * 0.5) r.fail("com_height", "must be above half the wheel radius");
  if (s.ground_clearance >= s.body_height) r.fail("ground_clearance", "must be below body_height");
  // The robot must be able to tip (both angles strictly below 90 deg): the stability
  // pyramid, the traversable orientation and the tip-over event all assume it.
  constexpr double kMaxTip = M_PI / 2 - 1e-6;
  if (!(s.roll_tip_angle() < kMaxTip))
    r.fail("com_height", "too low for the track: the roll tip angle must be below 90 deg");
  if (!(s.pitch_tip_angle() < kMaxTip))
    r.fail("com_height", "too low for the wheelbase: the pitch tip angle must be below 90 deg");
  return s;
}

}  // namespace capbench
