// capbench robot info [FILE] [--json]: a robot's resolved parameters, every field of the
// robot file with its unit and where its value came from (the robot file, the URDF it
// names, or the default), and its static tip-over angles about the wheel contacts.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "capbench/experiments/cli.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

namespace {

struct InfoArgs {
  std::string file;
  bool json = false;
};

std::string origin(const RobotSpec& r, const std::string& key) {
  const auto has = [&key](const std::vector<std::string>& keys) {
    for (const auto& k : keys)
      if (k == key) return true;
    return false;
  };
  return has(r.source.from_urdf) ? "urdf" : has(r.source.from_file) ? "file" : "default";
}

std::string fmt(double v, const char* f = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string value_text(const nlohmann::ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return fmt(v.get<double>());
  return v.dump();
}

std::string pad(std::string s, std::size_t n) {
  if (s.size() < n) s.append(n - s.size(), ' ');
  return s;
}

constexpr double kDeg = 180.0 / M_PI;

void print_text(const RobotSpec& r) {
  std::cout << "robot " << r.name << ": " << r.file << "\n";
  if (!r.source.urdf.empty()) {
    std::string wheels;
    for (const auto& w : r.source.wheel_joints) wheels += (wheels.empty() ? "" : ", ") + w;
    std::cout << "urdf: " << r.source.urdf << " (chassis link " << r.source.base_link << "; wheel joints, front left to rear right: "
              << wheels << ")\n";
  }
  std::cout << "  " << pad("key", 30) << pad("value", 12) << pad("unit", 9) << pad("from", 9) << "description\n";
  for (const settings::Row& row : settings::rows(settings::of(r), ""))
    std::cout << "  " << pad(row.key, 30) << pad(value_text(row.default_value), 12) << pad(row.unit, 9)
              << pad(origin(r, row.key), 9) << row.doc << "\n";
  std::cout << "static tip angles about the wheel contacts (a rigid robot at rest):\n"
            << "  roll   " << fmt(r.roll_tip_angle() * kDeg, "%.2f") << " deg = atan((track / 2) / com_height) = atan("
            << fmt(r.track / 2) << " / " << fmt(r.com_height) << ")\n"
            << "  pitch  " << fmt(r.pitch_tip_angle() * kDeg, "%.2f")
            << " deg = atan((wheelbase / 2) / com_height) = atan(" << fmt(r.wheelbase / 2) << " / " << fmt(r.com_height)
            << ")\n";
  const auto i = r.chassis_inertia();
  std::cout << "chassis inertia about the centre of mass, as the simulator uses it (from "
            << r.inertia_source() << ": "
            << (r.inertia.empty() ? "a solid box of body_length x body_width x body_height"
                                  : "every link's inertial, the wheels included")
            << ", for the total mass) [kg m^2]:\n"
            << "  ixx " << fmt(i[0]) << ", iyy " << fmt(i[1]) << ", izz " << fmt(i[2]) << ", ixy " << fmt(i[3])
            << ", ixz " << fmt(i[4]) << ", iyz " << fmt(i[5]) << "\n";
  if (!r.source.com_offset.empty())
    std::cout << "from the URDF, not used by the simulator (it puts the centre of mass over the middle of the wheels):\n"
              << "  centre of mass from the middle of the wheels [m]: x " << fmt(r.source.com_offset[0]) << ", y "
              << fmt(r.source.com_offset[1]) << "\n";
}

void print_json(const RobotSpec& r) {
  nlohmann::ordered_json j;
  j["file"] = r.file;
  j["urdf"] = r.source.urdf.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.source.urdf);
  j["robot"] = settings::to_json(settings::of(r));
  nlohmann::ordered_json units = nlohmann::ordered_json::object(), from = nlohmann::ordered_json::object();
  for (const settings::Row& row : settings::rows(settings::of(r), "")) {
    units[row.key] = row.unit;
    from[row.key] = origin(r, row.key);
  }
  j["units"] = units;
  j["from"] = from;
  j["tip_angles"] = {{"roll_rad", r.roll_tip_angle()},
                     {"pitch_rad", r.pitch_tip_angle()},
                     {"roll_deg", r.roll_tip_angle() * kDeg},
                     {"pitch_deg", r.pitch_tip_angle() * kDeg}};
  // What the simulator gives the chassis: ixx, iyy, izz, ixy, ixz, iyz about the centre of mass.
  j["inertia"] = {{"source", r.inertia_source()}, {"kg_m2", r.chassis_inertia()}};
  if (!r.source.urdf.empty()) {
    nlohmann::ordered_json u;
    u["base_link"] = r.source.base_link;
    u["wheel_joints"] = r.source.wheel_joints;  // front left, front right, rear left, rear right
    u["urdf_hash"] = r.source.urdf_hash;
    u["inertia_kg_m2"] = r.inertia;  // the URDF's, for its own mass: ixx, iyy, izz, ixy, ixz, iyz about the centre of mass
    u["com_offset_m"] = r.source.com_offset;  // x, y from the middle of the wheels: not used by the simulator
    j["urdf_model"] = u;
  }
  std::cout << j.dump(2) << "\n";
}

void info_command(const InfoArgs& a) {
  // No FILE, or a bare name: a built-in robot; anything else is a robot file's path.
  const std::string path = a.file.empty()                  ? builtin_robot_file(kDefaultRobot, "<cli>", "FILE")
                           : is_builtin_robot_name(a.file) ? builtin_robot_file(a.file, "<cli>", "FILE")
                                                           : a.file;
  const RobotSpec r = load_robot(path);
  if (a.json) print_json(r);
  else print_text(r);
}

}  // namespace

void add_robot_commands(CLI::App& app) {
  CLI::App* robot = app.add_subcommand("robot", "Inspect robots: the built-in ones and robot files");
  robot->require_subcommand(1);
  auto a = std::make_shared<InfoArgs>();
  CLI::App* info = robot->add_subcommand("info", "Print a robot's resolved parameters and static tip angles");
  info->add_option("FILE", a->file,
                   "robot YAML (which may name a URDF: `urdf: FILE`), or a built-in robot's name (default: " +
                       std::string(kDefaultRobot) + ")");
  info->add_flag("--json", a->json, "one JSON object instead of text");
  info->callback([a] { info_command(*a); });
}

}  // namespace capbench
