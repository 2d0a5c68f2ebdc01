// Robots from URDF (robot file `urdf: FILE`), the built-in robots and the data folder
// they come from: values checked by hand against the URDFs, bad URDFs refused with the
// file and the field named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "../support/fnv1a_oracle.hpp"
#include "../support/temp_dir.hpp"
#include "capbench/worlds/data_dir.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/world.hpp"
#include "capbench/worlds/yaml_reader.hpp"

using namespace capbench;
using capbench::testing::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string wheel(const std::string& name, double x, double y, const std::string& collision) {
  return "  <link name=\"" + name + "_link\">\n    <inertial><mass value=\"1\"/>"
         "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.01\"/></inertial>\n" +
         collision + "  </link>\n  <joint name=\"" + name + "\" type=\"continuous\">\n    <origin xyz=\"" +
         std::to_string(x) + " " + std::to_string(y) + " -0.05\"/>\n    <parent link=\"base_link\"/><child link=\"" +
         name + "_link\"/><axis xyz=\"0 1 0\"/>\n  </joint>\n";
}

const char* kCylinder =
    "    <collision><origin xyz=\"0 0 0\" rpy=\"1.5707963267948966 0 0\"/>"
    "<geometry><cylinder radius=\"0.15\" length=\"0.1\"/></geometry></collision>\n";

// A rover whose root is a footprint 0.2 m below base_link; a 0.8 x 0.5 x 0.2 m box on
// base_link (z -0.05 to 0.15) and a 0.4 x 0.3 x 0.02 m top plate fixed 0.15 m above it
// (to 0.17); 20 kg at (0.01, 0, 0.1) with inertia diag(1, 2, 3); four 1 kg wheels of
// radius 0.15 m and width 0.1 m at (+-0.3, +-0.25, -0.05). `wheels` replaces the wheels.
std::string rover_urdf(const std::string& wheels = "") {
  return "<?xml version=\"1.0\"?>\n<robot name=\"rover\">\n"
         "  <link name=\"base_footprint\"/>\n"
         "  <joint name=\"footprint\" type=\"fixed\"><origin xyz=\"0 0 0.2\"/>"
         "<parent link=\"base_footprint\"/><child link=\"base_link\"/></joint>\n"
         "  <link name=\"base_link\">\n"
         "    <inertial><origin xyz=\"0.01 0 0.1\"/><mass value=\"20\"/>"
         "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"3\"/></inertial>\n"
         "    <collision><origin xyz=\"0 0 0.05\"/><geometry><box size=\"0.8 0.5 0.2\"/></geometry></collision>\n"
         "  </link>\n"
         "  <link name=\"top_plate\"><collision><origin xyz=\"0 0 0.01\"/>"
         "<geometry><box size=\"0.4 0.3 0.02\"/></geometry></collision></link>\n"
         "  <joint name=\"top_plate_joint\" type=\"fixed\"><origin xyz=\"0 0 0.15\"/>"
         "<parent link=\"base_link\"/><child link=\"top_plate\"/></joint>\n" +
         (wheels.empty() ? wheel("wheel_fl", 0.3, 0.25, kCylinder) + wheel("wheel_fr", 0.3, -0.25, kCylinder) +
                               wheel("wheel_rl", -0.3, 0.25, kCylinder) + wheel("wheel_rr", -0.3, -0.25, kCylinder)
                         : wheels) +
         "</robot>\n";
}

bool has(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

InputError load_error(const std::string& path) {
  try {
    load_robot(path);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << path;
  return InputError("", "", "");
}

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_.empty()) ::unsetenv(name_);
    else ::setenv(name_, old_.c_str(), 1);
  }

 private:
  const char* name_;
  std::string old_;
};

}  // namespace

TEST(RobotUrdf, GeometryAndMassFromTheUrdfTheRestFromTheYaml) {
  TempDir d;
  d.write("rover.urdf", rover_urdf());
  const RobotSpec r = load_robot(d.write("rover.yaml", "urdf: rover.urdf\nmax_speed: 0.7\nsim:\n  track_factor: 1.2\n"));
  EXPECT_EQ(r.name, "rover");  // the URDF's, as the robot file names none
  EXPECT_DOUBLE_EQ(r.track, 0.5);
  EXPECT_DOUBLE_EQ(r.wheelbase, 0.6);
  EXPECT_DOUBLE_EQ(r.wheel_radius, 0.15);
  EXPECT_DOUBLE_EQ(r.wheel_width, 0.1);
  // The boxes span x +-0.4, y +-0.25, z -0.05..0.17 in base_link; over the wheels x
  // +-(0.3 + 0.15), y +-(0.25 + 0.05); the ground is 0.05 + 0.15 = 0.2 m below base_link.
  EXPECT_NEAR(r.body_length, 0.9, 1e-12);
  EXPECT_NEAR(r.body_width, 0.6, 1e-12);
  EXPECT_NEAR(r.body_height, 0.37, 1e-12);
  EXPECT_NEAR(r.ground_clearance, 0.15, 1e-12);
  // 24 kg; the centre of mass at x = 20 * 0.01 / 24, z = (20 * 0.1 - 4 * 0.05) / 24 =
  // 0.075 in base_link, 0.275 m above the ground.
  EXPECT_DOUBLE_EQ(r.mass, 24.0);
  EXPECT_NEAR(r.com_height, 0.275, 1e-12);
  ASSERT_EQ(r.source.com_offset.size(), 2u);
  EXPECT_NEAR(r.source.com_offset[0], 0.2 / 24, 1e-12);
  EXPECT_NEAR(r.source.com_offset[1], 0.0, 1e-12);
  // About the centre of mass (parallel axes): Ixx = 1 + 20 * 0.025^2 + 4 * (0.01 +
  // 0.25^2 + 0.125^2) = 1.365; Iyy = 2 + 20 * ((1/600)^2 + 0.025^2) + 4 * (0.02 +
  // 0.125^2) + 2 * ((35/120)^2 + (37/120)^2) = 2.515333; Izz = 3 + 20 / 600^2 + 4 *
  // (0.01 + 0.25^2) + 2 * ((35/120)^2 + (37/120)^2) = 3.650333; Ixz = -20 * (1/600) *
  // 0.025 + 0.125 * 2 * (35/120 - 37/120) = -0.005; Ixy = Iyz = 0 by symmetry.
  ASSERT_EQ(r.inertia.size(), 6u);
  EXPECT_NEAR(r.inertia[0], 1.365, 1e-9);
  EXPECT_NEAR(r.inertia[1], 2.5153333333, 1e-9);
  EXPECT_NEAR(r.inertia[2], 3.6503333333, 1e-9);
  EXPECT_NEAR(r.inertia[3], 0.0, 1e-12);
  EXPECT_NEAR(r.inertia[4], -0.005, 1e-12);
  EXPECT_NEAR(r.inertia[5], 0.0, 1e-12);
  // The simulator's: the URDF's, scaled for a payload (none here).
  EXPECT_STREQ(r.inertia_source(), "urdf");
  EXPECT_NEAR(r.chassis_inertia()[4], -0.005, 1e-12);
  // Whatever the URDF does not give is the robot file's, else the default.
  EXPECT_DOUBLE_EQ(r.max_speed, 0.7);
  EXPECT_DOUBLE_EQ(r.sim.track_factor, 1.2);
  EXPECT_DOUBLE_EQ(r.max_yaw_rate, RobotSpec{}.max_yaw_rate);
  // Where each value came from.
  EXPECT_EQ(r.source.urdf, fs::path(d.file("rover.urdf")).lexically_normal().string());
  EXPECT_EQ(r.source.urdf_given, "rover.urdf");
  EXPECT_EQ(r.source.base_link, "base_link");
  EXPECT_EQ(r.source.wheel_joints, (std::vector<std::string>{"wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"}));
  for (const char* k : {"name", "track", "wheelbase", "wheel_radius", "wheel_width", "body_length", "body_width",
                        "body_height", "ground_clearance", "mass", "com_height"})
    EXPECT_TRUE(has(r.source.from_urdf, k)) << k;
  EXPECT_FALSE(has(r.source.from_urdf, "max_speed"));
  EXPECT_EQ(r.source.from_file, (std::vector<std::string>{"max_speed", "sim.track_factor"}));
  EXPECT_NEAR(r.roll_tip_angle(), std::atan(0.25 / 0.275), 1e-12);
  EXPECT_NEAR(r.pitch_tip_angle(), std::atan(0.3 / 0.275), 1e-12);
}

// A saved config records every resolved value; a replay reads them back without the URDF.
TEST(RobotUrdf, TheResolvedValuesReplayWithoutTheUrdf) {
  const RobotSpec husky = load_robot(capbench::testing::source_dir() + "/worlds/robots/husky.yaml");
  const nlohmann::ordered_json j = settings::to_json(settings::of(husky));
  const RobotSpec back = read_robot(YamlReader(YAML::Load(j.dump()), "summary.json", "config.robot"));
  EXPECT_EQ(settings::to_json(settings::of(back)), j);
  EXPECT_DOUBLE_EQ(back.com_height, husky.com_height);
}

// FNV-1a 64 over a file's bytes as 16 hex digits (what file_content_hash gives), from
// the tests' own oracle.
std::string fnv1a_hex(const std::string& bytes) { return capbench::testing::fnv1a64_hex(bytes); }

// The URDF's content hash is of its bytes, as the robot file's file_hash is: a comment
// changes it, the folder does not.
TEST(RobotUrdf, TheUrdfsContentHashIsOfItsBytes) {
  TempDir d;
  const std::string urdf = rover_urdf();
  for (const char* dir : {"a", "b", "c"}) fs::create_directories(d.file(dir));
  d.write("a/rover.urdf", urdf);
  d.write("b/rover.urdf", urdf);
  d.write("c/rover.urdf", urdf + "<!-- a comment -->\n");
  const auto hash = [&](const char* dir) {
    return load_robot(d.write(std::string(dir) + "/rover.yaml", "urdf: rover.urdf\n")).source.urdf_hash;
  };
  EXPECT_EQ(hash("a"), fnv1a_hex(urdf));
  EXPECT_EQ(fnv1a_hex(""), "cbf29ce484222325");  // the FNV-1a 64 offset basis: the oracle is FNV-1a
  EXPECT_EQ(hash("b"), hash("a"));
  EXPECT_NE(hash("c"), hash("a"));
  // A robot file without a URDF has none.
  EXPECT_TRUE(load_robot(d.write("plain.yaml", "name: plain\n")).source.urdf_hash.empty());
}

// The inertia the simulator uses: a URDF's (scaled with a payload, as if spread like the
// robot's own mass), else a solid box's; a URDF whose inertials sum to no rigid body's
// tensor is refused, naming the URDF.
TEST(RobotUrdf, ChassisInertiaFromTheUrdfElseABox) {
  TempDir d;
  d.write("rover.urdf", rover_urdf());
  const RobotSpec r = load_robot(d.write("rover.yaml", "urdf: rover.urdf\npayload: 12\n"));
  const auto i = r.chassis_inertia();
  for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(i[k], r.inertia[k] * 36.0 / 24.0, 1e-12) << k;

  const RobotSpec scout = load_robot(capbench::testing::source_dir() + "/worlds/robots/scout2.yaml");
  EXPECT_TRUE(scout.inertia.empty());
  EXPECT_STREQ(scout.inertia_source(), "box");
  // 62 kg, 0.93 x 0.699 x 0.348 m, the centre of mass 0.35 m up: 0.176 m above the box's middle.
  const double m = 62.0, dz = 0.348 / 2 - 0.35;
  const auto b = scout.chassis_inertia();
  EXPECT_NEAR(b[0], m * (0.699 * 0.699 + 0.348 * 0.348) / 12 + m * dz * dz, 1e-12);
  EXPECT_NEAR(b[1], m * (0.93 * 0.93 + 0.348 * 0.348) / 12 + m * dz * dz, 1e-12);
  EXPECT_NEAR(b[2], m * (0.93 * 0.93 + 0.699 * 0.699) / 12, 1e-12);
  EXPECT_EQ(b[3], 0.0);

  // izz 30 exceeds ixx + iyy: no rigid body.
  std::string flat = rover_urdf();
  const std::string base = "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"3\"";
  ASSERT_NE(flat.find(base), std::string::npos);
  flat.replace(flat.find(base), base.size(), "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"30\"");
  d.write("flat.urdf", flat);
  const InputError e = load_error(d.write("flat.yaml", "urdf: flat.urdf\n"));
  EXPECT_EQ(e.file(), d.file("flat.urdf"));
  EXPECT_EQ(e.field(), "inertia");
  EXPECT_NE(e.rule().find("not a rigid body's inertia"), std::string::npos) << e.what();
  EXPECT_THROW(check_inertia({1, 1, 1, 0, 0}, "f", "inertia"), InputError);
  EXPECT_THROW(check_inertia({1, 1, 1, 0, 0, std::nan("")}, "f", "inertia"), InputError);
  EXPECT_THROW(check_inertia({-1, 2, 2, 0, 0, 0}, "f", "inertia"), InputError);
  EXPECT_NO_THROW(check_inertia({1, 1, 2, 0, 0, 0}, "f", "inertia"));  // a flat plate, at the limit
  EXPECT_NO_THROW(check_inertia({}, "f", "inertia"));                  // none: the box
}

// The shipped second robot against its datasheet (husky.urdf's comments).
TEST(RobotUrdf, HuskyMatchesItsDatasheet) {
  const RobotSpec r = load_robot(capbench::testing::source_dir() + "/worlds/robots/husky.yaml");
  EXPECT_EQ(r.name, "husky");
  EXPECT_NEAR(r.track, 0.555, 1e-12);
  EXPECT_NEAR(r.wheelbase, 0.512, 1e-12);
  EXPECT_NEAR(r.wheel_radius, 0.1651, 1e-12);
  EXPECT_NEAR(r.wheel_width, 0.1143, 1e-12);
  EXPECT_NEAR(r.body_length, 0.990, 1e-12);
  EXPECT_NEAR(r.body_width, 0.555 + 0.1143, 1e-12);  // over the wheels: the datasheet's 670 mm
  EXPECT_NEAR(r.body_height, 0.390, 1e-12);
  EXPECT_NEAR(r.ground_clearance, 0.130, 1e-12);
  EXPECT_NEAR(r.mass, 50.0, 1e-9);
  // (39.452 * (0.064 + 0.13) + 4 * 2.637 * 0.1651) / 50.
  EXPECT_NEAR(r.com_height, 0.187903256, 1e-9);
  EXPECT_DOUBLE_EQ(r.max_speed, 1.0);
  EXPECT_DOUBLE_EQ(r.sim.max_wheel_speed, 1.0);
  EXPECT_NEAR(r.roll_tip_angle() * kDeg, 55.90, 0.01);
  EXPECT_NEAR(r.pitch_tip_angle() * kDeg, 53.72, 0.01);
  EXPECT_EQ(r.source.wheel_joints,
            (std::vector<std::string>{"front_left_wheel", "front_right_wheel", "rear_left_wheel", "rear_right_wheel"}));
}

TEST(RobotUrdf, NamedWheelJointsAndMeshWheelsTakeTheRadiusFromTheYaml) {
  TempDir d;
  const std::string mesh = "    <collision><geometry><mesh filename=\"wheel.dae\"/></geometry></collision>\n";
  d.write("rover.urdf", rover_urdf(wheel("a", 0.3, 0.25, mesh) + wheel("b", 0.3, -0.25, mesh) +
                                   wheel("c", -0.3, 0.25, mesh) + wheel("d", -0.3, -0.25, mesh)));
  const RobotSpec r = load_robot(d.write("rover.yaml", "name: mine\nurdf: rover.urdf\nwheel_radius: 0.12\n"
                                                       "urdf_wheels: {front_left: a, front_right: b, rear_left: c, "
                                                       "rear_right: d}\n"));
  EXPECT_EQ(r.name, "mine");
  EXPECT_DOUBLE_EQ(r.wheel_radius, 0.12);
  EXPECT_FALSE(has(r.source.from_urdf, "wheel_radius"));
  EXPECT_FALSE(has(r.source.from_urdf, "name"));
  // The ground lies 0.05 + 0.12 m below base_link now.
  EXPECT_NEAR(r.com_height, 0.075 + 0.17, 1e-12);
  EXPECT_NEAR(r.ground_clearance, -0.05 + 0.17, 1e-12);
}

TEST(RobotUrdf, BadUrdfsNameTheFileAndTheField) {
  TempDir d;
  // Three wheels.
  d.write("three.urdf", rover_urdf(wheel("wheel_fl", 0.3, 0.25, kCylinder) + wheel("wheel_fr", 0.3, -0.25, kCylinder) +
                                   wheel("wheel_rl", -0.3, 0.25, kCylinder)));
  InputError e = load_error(d.write("three.yaml", "urdf: three.urdf\n"));
  EXPECT_EQ(e.file(), d.file("three.urdf"));
  EXPECT_EQ(e.field(), "wheel joints");
  EXPECT_NE(e.rule().find("found 3"), std::string::npos) << e.what();
  // Not XML.
  d.write("text.urdf", "this is not XML\n");
  e = load_error(d.write("text.yaml", "urdf: text.urdf\n"));
  EXPECT_EQ(e.file(), d.file("text.urdf"));
  EXPECT_NE(e.rule().find("not a valid URDF"), std::string::npos) << e.what();
  // An element the parser skips (a box of two sizes) is an error, not a missing part.
  std::string two = rover_urdf();
  two.replace(two.find("size=\"0.8 0.5 0.2\""), 18, "size=\"0.8 0.5\"");
  d.write("two.urdf", two);
  e = load_error(d.write("two.yaml", "urdf: two.urdf\n"));
  EXPECT_EQ(e.file(), d.file("two.urdf"));
  EXPECT_NE(e.rule().find("not a valid URDF"), std::string::npos) << e.what();
  // XML but no robot.
  d.write("empty.urdf", "<?xml version=\"1.0\"?>\n<robot name=\"x\"/>\n");
  e = load_error(d.write("empty.yaml", "urdf: empty.urdf\n"));
  EXPECT_EQ(e.file(), d.file("empty.urdf"));
  // Missing file.
  e = load_error(d.write("gone.yaml", "urdf: gone.urdf\n"));
  EXPECT_EQ(e.file(), d.file("gone.urdf"));
  EXPECT_NE(e.rule().find("file not found"), std::string::npos);
  // A key both give.
  d.write("rover.urdf", rover_urdf());
  e = load_error(d.write("twice.yaml", "urdf: rover.urdf\ntrack: 0.6\n"));
  EXPECT_EQ(e.file(), d.file("twice.yaml"));
  EXPECT_EQ(e.field(), "track");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.rule().find("is given by the URDF"), std::string::npos) << e.what();
  // A wheel joint the URDF lacks; all four or none.
  e = load_error(d.write("nojoint.yaml", "urdf: rover.urdf\nurdf_wheels: {front_left: nope, front_right: wheel_fr, "
                                         "rear_left: wheel_rl, rear_right: wheel_rr}\n"));
  EXPECT_EQ(e.file(), d.file("nojoint.yaml"));
  EXPECT_EQ(e.field(), "urdf_wheels.front_left");
  e = load_error(d.write("some.yaml", "urdf: rover.urdf\nurdf_wheels: {front_left: wheel_fl}\n"));
  EXPECT_EQ(e.field(), "urdf_wheels.front_right");
  e = load_error(d.write("nobase.yaml", "urdf: rover.urdf\nurdf_base_link: chassis\n"));
  EXPECT_EQ(e.field(), "urdf_base_link");
  e = load_error(d.write("orphan.yaml", "urdf_base_link: base_link\n"));
  EXPECT_EQ(e.field(), "urdf_base_link");
  // An axle along z, a radius out of range (the field's rule, naming the URDF).
  std::string up = rover_urdf();
  up.replace(up.find("<axis xyz=\"0 1 0\"/>"), 19, "<axis xyz=\"0 0 1\"/>");
  d.write("up.urdf", up);
  e = load_error(d.write("up.yaml", "urdf: up.urdf\n"));
  EXPECT_EQ(e.field(), "joint wheel_fl");
  std::string huge = rover_urdf();
  for (std::size_t p = huge.find("radius=\"0.15\""); p != std::string::npos; p = huge.find("radius=\"0.15\"", p))
    huge.replace(p, 13, "radius=\"9.00\"");
  d.write("huge.urdf", huge);
  e = load_error(d.write("huge.yaml", "urdf: huge.urdf\n"));
  EXPECT_EQ(e.file(), d.file("huge.urdf"));
  EXPECT_EQ(e.field(), "wheel_radius");
  EXPECT_NE(e.rule().find("must be in [0.01, 5] m"), std::string::npos) << e.what();
}

TEST(BuiltinRobot, NamesResolveInTheDataFolder) {
  EXPECT_EQ(data_dir(), capbench::testing::source_dir() + "/worlds");
  EXPECT_EQ(builtin_robot_file("scout2", "w.yaml", "robot"),
            fs::path(capbench::testing::source_dir() + "/worlds/robots/scout2.yaml").lexically_normal().string());
  EXPECT_TRUE(is_builtin_robot_name("scout2"));
  EXPECT_TRUE(is_builtin_robot_name("husky"));
  EXPECT_FALSE(is_builtin_robot_name("scout2.yaml"));
  EXPECT_FALSE(is_builtin_robot_name("robots/scout2"));
  EXPECT_FALSE(is_builtin_robot_name(""));
  try {
    builtin_robot_file("tank", "w.yaml", "robot");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "w.yaml");
    EXPECT_EQ(e.field(), "robot");
    EXPECT_NE(e.rule().find("known: husky, scout2"), std::string::npos) << e.what();
  }
  // CAPBENCH_DATA_DIR moves the data folder (an installed capbench's, say).
  TempDir d;
  fs::create_directories(d.file("robots"));
  fs::copy_file(capbench::testing::source_dir() + "/worlds/robots/scout2.yaml", d.file("robots/scout2.yaml"));
  const ScopedEnv env("CAPBENCH_DATA_DIR", d.path());
  EXPECT_EQ(builtin_robot_file("scout2", "w.yaml", "robot"), d.file("robots/scout2.yaml"));
  EXPECT_THROW(builtin_robot_file("husky", "w.yaml", "robot"), InputError);
}

// A world file in an empty folder, naming no robot, gets the built-in Scout 2.0; a bare
// name is a built-in robot; a path stays relative to the world file.
TEST(BuiltinRobot, WorldFilesNamingNoRobotGetTheScout) {
  TempDir d;
  const std::string body = "terrain: {generator: plane, size: [10, 10], resolution: 0.1}\n"
                           "tasks:\n  - {name: default, start: [2, 2, 0], goal: [6, 2]}\n";
  const std::string scout = builtin_robot_file("scout2", "", "");
  EXPECT_EQ(load_world(d.write("none.yaml", "name: none\n" + body)).robot_file, scout);
  EXPECT_EQ(load_world(d.write("bare.yaml", "name: bare\nrobot: scout2\n" + body)).robot_file, scout);
  EXPECT_EQ(load_world(d.write("husky.yaml", "name: h\nrobot: husky\n" + body)).robot_file,
            builtin_robot_file("husky", "", ""));
  EXPECT_EQ(load_world(d.write("rel.yaml", "name: rel\nrobot: robots/mine.yaml\n" + body)).robot_file,
            d.file("robots/mine.yaml"));
  try {
    load_world(d.write("tank.yaml", "name: tank\nrobot: tank\n" + body));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), d.file("tank.yaml"));
    EXPECT_EQ(e.field(), "robot");
  }
  EXPECT_EQ(load_robot(scout).name, "scout2");
}
