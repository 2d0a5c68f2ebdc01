#include "capbench/worlds/robot.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "capbench/worlds/data_dir.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/yaml_reader.hpp"
#include "robot_urdf.hpp"

namespace capbench {

double RobotSpec::roll_tip_angle() const { return std::atan2(track / 2, com_height); }
double RobotSpec::pitch_tip_angle() const { return std::atan2(wheelbase / 2, com_height); }

std::array<double, 6> RobotSpec::chassis_inertia() const {
  const double m = total_mass();
  if (!inertia.empty()) {
    const double scale = m / mass;  // exactly 1 without a payload
    return {inertia[0] * scale, inertia[1] * scale, inertia[2] * scale,
            inertia[3] * scale, inertia[4] * scale, inertia[5] * scale};
  }
  // A solid box of the full robot height (wheels included) about the centre of mass:
  // close enough for the Scout's yaw and tip dynamics.
  const double L = body_length, W = body_width, H = body_height;
  const double dz = H / 2 - com_height;
  return {m * (W * W + H * H) / 12 + m * dz * dz, m * (L * L + H * H) / 12 + m * dz * dz, m * (L * L + W * W) / 12,
          0.0, 0.0, 0.0};
}

void check_inertia(const std::vector<double>& inertia, const std::string& file, const std::string& field) {
  if (inertia.empty()) return;
  if (inertia.size() != 6) throw InputError(file, field, "needs six numbers: ixx, iyy, izz, ixy, ixz, iyz [kg m^2]");
  for (const double v : inertia)
    if (!std::isfinite(v)) throw InputError(file, field, "must be finite");
  Eigen::Matrix3d t;
  t << inertia[0], inertia[3], inertia[4], inertia[3], inertia[1], inertia[5], inertia[4], inertia[5], inertia[2];
  const Eigen::Vector3d p = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(t, Eigen::EigenvaluesOnly).eigenvalues();
  // A flat plate meets the triangle inequality with equality; rounding may pass it by a hair.
  const double slack = 1e-9 * p.cwiseAbs().sum();
  std::ostringstream moments;
  moments.precision(6);
  moments << p[0] << ", " << p[1] << ", " << p[2];
  if (!(p[0] > 0) || p[2] > p[0] + p[1] + slack)
    throw InputError(file, field,
                     "is not a rigid body's inertia (principal moments " + moments.str() +
                         " kg m^2: each must be > 0 and at most the sum of the other two)");
}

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

namespace {

namespace fs = std::filesystem;

// The rules across fields, after each field's own range; `fail(key, rule)` throws.
template <class Fail>
void check_robot(const RobotSpec& s, Fail fail) {
  if (s.com_height <= s.wheel_radius * 0.5) fail("com_height", "must be above half the wheel radius");
  if (s.ground_clearance >= s.body_height) fail("ground_clearance", "must be below body_height");
  // The robot must be able to tip (both angles strictly below 90 deg): the stability
  // pyramid, the traversable orientation and the tip-over event all assume it.
  constexpr double kMaxTip = M_PI / 2 - 1e-6;
  if (!(s.roll_tip_angle() < kMaxTip)) fail("com_height", "too low for the track: the roll tip angle must be below 90 deg");
  if (!(s.pitch_tip_angle() < kMaxTip))
    fail("com_height", "too low for the wheelbase: the pitch tip angle must be below 90 deg");
}

// True when the mapping has the dotted key ("sim.track_factor").
bool has_key(const YAML::Node& node, const std::string& dotted) {
  const std::size_t dot = dotted.find('.');
  if (!node.IsMap()) return false;
  const YAML::Node v = node[dotted.substr(0, dot)];
  if (!v.IsDefined()) return false;
  return dot == std::string::npos || has_key(v, dotted.substr(dot + 1));
}

// Sets the number fields named in `values` (dotted keys).
class Assign : public settings::Visitor {
 public:
  Assign(const std::map<std::string, double>& values, std::string prefix) : values_(values), prefix_(std::move(prefix)) {}
  void number(const char* key, double& v, const settings::Spec&) override {
    if (const auto it = values_.find(prefix_ + key); it != values_.end()) v = it->second;
  }
  void integer(const char*, int&, const settings::Spec&) override {}
  void count64(const char*, std::uint64_t&, const settings::Spec&) override {}
  void flag(const char*, bool&, const settings::Spec&) override {}
  void text(const char*, std::string&, const settings::Spec&) override {}
  void choice(const char*, std::string&, const std::vector<std::string>&, const settings::Spec&) override {}
  void numbers(const char*, std::vector<double>&, std::size_t, std::size_t, const settings::Spec&) override {}
  void group(const char* key, const std::function<void(settings::Visitor&)>& fields) override {
    Assign sub(values_, prefix_ + key + ".");
    fields(sub);
  }

 private:
  const std::map<std::string, double>& values_;
  std::string prefix_;
};

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Geometry and mass from the URDF the robot file names, the rest from the robot file. A
// key both give is refused, so that no value silently wins over another.
RobotSpec read_urdf_based(const YamlReader& r, const UrdfSource& src, const std::string& path) {
  RobotSpec s;
  settings::read_yaml(r, settings::of(s));
  r.finish();
  const fs::path urdf = fs::path(src.file).is_absolute() ? fs::path(src.file)
                                                          : fs::absolute(path).parent_path() / src.file;
  s.source.urdf = urdf.lexically_normal().string();
  s.source.urdf_given = src.file;
  const UrdfRobot u = read_urdf_robot(s.source.urdf, src, path, s.wheel_radius, s.wheel_width);
  s.source.urdf_hash = u.content_hash;
  for (const auto& [key, value] : u.values)
    if (has_key(r.node(), key))
      r.fail(key, "is given by the URDF (" + s.source.urdf + ": " + num(value) + "): remove it here");
  Assign assign(u.values, "");
  s.fields(assign);
  for (const auto& kv : u.values) s.source.from_urdf.push_back(kv.first);
  if (!r.has("name") && !u.name.empty()) {
    s.name = u.name;
    s.source.from_urdf.push_back("name");
  }
  s.source.base_link = u.base_link;
  s.source.wheel_joints = u.wheel_joints;
  check_inertia(u.inertia, s.source.urdf, "inertia");
  s.inertia = u.inertia;
  s.source.com_offset = u.com_offset;
  // Every value the URDF gave within its field's range, then the rules across fields,
  // naming the file the offending value came from.
  settings::validate(settings::of(s), s.source.urdf, "");
  const auto from_urdf = [&s](const std::string& key) {
    return std::find(s.source.from_urdf.begin(), s.source.from_urdf.end(), key) != s.source.from_urdf.end();
  };
  check_robot(s, [&](const std::string& key, const std::string& rule) {
    if (from_urdf(key)) throw InputError(s.source.urdf, key, rule);
    r.fail(key, rule);
  });
  return s;
}

}  // namespace

RobotSpec load_robot(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  const YamlReader r(root, path);
  UrdfSource src;
  settings::read_yaml(r, settings::of(src));
  if (src.file.empty())
    for (const char* key : {"urdf_base_link", "urdf_wheels"})
      if (r.has(key)) r.fail(key, "needs `urdf: FILE`");
  RobotSpec s = src.file.empty() ? read_robot(r) : read_urdf_based(r, src, path);
  s.file = path;
  RobotSpec keys;
  for (const std::string& key : settings::keys(settings::of(keys), ""))
    if (has_key(root, key)) s.source.from_file.push_back(key);
  return s;
}

RobotSpec read_robot(const YamlReader& r) {
  RobotSpec s;
  settings::read_yaml(r, settings::of(s));
  r.finish();
  check_robot(s, [&r](const std::string& key, const std::string& rule) { r.fail(key, rule); });
  return s;
}

// ---- the built-in robots ----

bool is_builtin_robot_name(const std::string& ref) {
  if (ref.empty() || ref.size() > kMaxNameLength) return false;
  for (const char c : ref)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string builtin_robot_file(const std::string& name, const std::string& file, const std::string& field) {
  const fs::path dir = fs::path(data_dir()) / "robots";
  std::error_code ec;
  if (is_builtin_robot_name(name) && fs::is_regular_file(dir / (name + ".yaml"), ec))
    return (dir / (name + ".yaml")).lexically_normal().string();
  std::vector<std::string> known;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".yaml" && is_builtin_robot_name(e.path().stem().string()))
      known.push_back(e.path().stem().string());
  std::sort(known.begin(), known.end());
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  throw InputError(file, field,
                   "no built-in robot '" + excerpt(name) + "' in " + dir.string() + " (known: " +
                       (list.empty() ? "none; set CAPBENCH_DATA_DIR to capbench's data folder" : list) +
                       "; a robot file is a path with its .yaml)");
}

std::string resolve_robot_ref(const std::string& ref, const std::string& base_dir, const std::string& file,
                              const std::string& field) {
  if (is_builtin_robot_name(ref)) return builtin_robot_file(ref, file, field);
  fs::path p(ref);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return p.lexically_normal().string();
}

}  // namespace capbench
