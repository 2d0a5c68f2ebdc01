#include "capbench/worlds/robot.hpp"

#include <cmath>

#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

double RobotSpec::roll_tip_angle() const { return std::atan2(track / 2, com_height); }
double RobotSpec::pitch_tip_angle() const { return std::atan2(wheelbase / 2, com_height); }

RobotSpec load_robot(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  YamlReader r(root, path);
  RobotSpec s;
  s.file = path;
  s.name = r.get_string("name", s.name);
  auto pos = [&](const YamlReader& rd, const char* key, double& v) {
    v = rd.get_double(key, v);
    require_positive(rd, key, v);
  };
  // Lengths of a ground robot: positive and at most 100 m (a 1e36 m track parses as a
  // number but makes the tip angles exactly 90 deg in double precision).
  auto len = [&](const YamlReader& rd, const char* key, double& v) {
    pos(rd, key, v);
    if (v > 100.0) rd.fail(key, "must be at most 100 m");
  };
  len(r, "body_length", s.body_length);
  len(r, "body_width", s.body_width);
  len(r, "body_height", s.body_height);
  len(r, "wheelbase", s.wheelbase);
  len(r, "track", s.track);
  len(r, "wheel_radius", s.wheel_radius);
  len(r, "wheel_width", s.wheel_width);
  len(r, "ground_clearance", s.ground_clearance);
  pos(r, "mass", s.mass);
  s.payload = r.get_double("payload", s.payload);
  require_non_negative(r, "payload", s.payload);
  len(r, "com_height", s.com_height);
  pos(r, "max_speed", s.max_speed);
  pos(r, "max_yaw_rate", s.max_yaw_rate);
  pos(r, "max_accel", s.max_accel);
  pos(r, "max_yaw_accel", s.max_yaw_accel);
  if (r.has("sim")) {
    const YamlReader q = r.child("sim");
    pos(q, "suspension_stiffness", s.sim.suspension_stiffness);
    pos(q, "suspension_damping", s.sim.suspension_damping);
    pos(q, "suspension_compression", s.sim.suspension_compression);
    len(q, "suspension_rest_length", s.sim.suspension_rest_length);
    len(q, "max_suspension_travel", s.sim.max_suspension_travel);
    pos(q, "friction", s.sim.friction);
    pos(q, "friction_stick_length", s.sim.friction_stick_length);
    pos(q, "friction_damping_ratio", s.sim.friction_damping_ratio);
    pos(q, "drive_time_constant", s.sim.drive_time_constant);
    pos(q, "max_wheel_speed", s.sim.max_wheel_speed);
    s.sim.turn_slip_factor = q.get_double("turn_slip_factor", s.sim.turn_slip_factor);
    if (s.sim.turn_slip_factor != 0.0 && s.sim.turn_slip_factor < 1.0)
      q.fail("turn_slip_factor", "must be 0 (derived) or >= 1");
    s.sim.yaw_rate_gain = q.get_double("yaw_rate_gain", s.sim.yaw_rate_gain);
    require_non_negative(q, "yaw_rate_gain", s.sim.yaw_rate_gain);
    s.sim.yaw_trim_limit = q.get_double("yaw_trim_limit", s.sim.yaw_trim_limit);
    require_non_negative(q, "yaw_trim_limit", s.sim.yaw_trim_limit);
    q.finish();
  } else {
    r.mark_used("sim");
  }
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
