#include <gtest/gtest.h>

#include "../support/temp_dir.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

using namespace capbench;
using capbench::testing::TempDir;

namespace {
const char* kGood = R"(name: tiny
robot: ROBOT
terrain: {generator: plane, size: [4, 4], resolution: 0.1, slope_deg: 10}
obstacles:
  - {x: 2, y: 2, radius: 0.2, height: 3}
tasks:
  - {name: default, start: [0.5, 0.5, 0.0], goal: [3.5, 3.5]}
)";

std::string with_robot(std::string s) {
  s.replace(s.find("ROBOT"), 5, capbench::testing::source_dir() + "/worlds/robots/scout2.yaml");
  return s;
}

InputError load_error(const std::string& yaml) {
  TempDir d;
  const std::string f = d.write("w.yaml", yaml);
  try {
    load_world(f);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return InputError("", "", "");
}
}  // namespace

TEST(WorldFile, LoadsAGoodFile) {
  TempDir d;
  const World w = load_world(d.write("w.yaml", with_robot(kGood)));
  EXPECT_EQ(w.name, "tiny");
  EXPECT_EQ(w.trees.size(), 1u);
  EXPECT_EQ(w.task("default").goal_x, 3.5);
  EXPECT_THROW(w.task("nope"), InputError);
  EXPECT_THROW(w.check_position(2.1, 2.0, 0.3, "start"), InputError);
  EXPECT_THROW(w.check_position(9, 2.0, 0.3, "start"), InputError);
  EXPECT_NO_THROW(w.check_position(1, 1, 0.3, "start"));
  const Heightfield m = w.mapped_heights();
  EXPECT_NEAR(m.height(2, 2) - w.ground.height(2, 2), 3.0, 1e-9);
}

TEST(WorldFile, UnknownKeyNamesFieldAndLine) {
  std::string y = with_robot(kGood);
  y.replace(y.find("slope_deg"), 9, "slope_dgr");
  const InputError e = load_error(y);
  EXPECT_EQ(e.field(), "terrain.slope_dgr");
  EXPECT_EQ(e.line(), 3);
  const InputError top = load_error("colour: red\n" + with_robot(kGood));
  EXPECT_EQ(top.field(), "colour");
  EXPECT_EQ(top.line(), 1);
}

TEST(WorldFile, WrongTypesAndRules) {
  const std::string g = with_robot(kGood);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string y = g;
    y.replace(y.find(from), from.size(), to);
    return y;
  };
  EXPECT_EQ(load_error(replaced("resolution: 0.1", "resolution: fine")).field(), "terrain.resolution");
  EXPECT_EQ(load_error(replaced("resolution: 0.1", "resolution: -0.1")).field(), "terrain.resolution");
  EXPECT_EQ(load_error(replaced("resolution: 0.1", "resolution: .nan")).field(), "terrain.resolution");
  EXPECT_EQ(load_error(replaced("radius: 0.2", "radius: -1")).field(), "obstacles[0].radius");
  EXPECT_EQ(load_error(replaced("goal: [3.5, 3.5]", "goal: [30, 3.5]")).field(), "tasks[0].goal");
  EXPECT_EQ(load_error(replaced("start: [0.5, 0.5, 0.0]", "start: 7")).field(), "tasks[0].start");
  EXPECT_EQ(load_error(replaced("name: tiny\n", "")).field(), "name");
  EXPECT_EQ(load_error(replaced("{x: 2,", "{x: [2],")).field(), "obstacles[0].x");
  EXPECT_EQ(load_error("name: [unclosed\n").field(), "");
}

TEST(WorldFile, MissingFileIsAnInputError) {
  try {
    load_world("/nonexistent/world.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/world.yaml"), std::string::npos);
  }
}

TEST(RobotFile, ScoutFactsAndTipAngles) {
  const RobotSpec s = load_robot(capbench::testing::source_dir() + "/worlds/robots/scout2.yaml");
  EXPECT_DOUBLE_EQ(s.track, 0.583);
  EXPECT_DOUBLE_EQ(s.wheelbase, 0.498);
  EXPECT_DOUBLE_EQ(s.mass, 62.0);
  EXPECT_NEAR(s.pitch_tip_angle() * 180 / M_PI, 35.43, 0.05);
  EXPECT_NEAR(s.roll_tip_angle() * 180 / M_PI, 39.79, 0.05);
}

TEST(RobotFile, BadValues) {
  TempDir d;
  try {
    load_robot(d.write("r.yaml", "name: x\nmass: -3\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "mass");
    EXPECT_EQ(e.line(), 2);
  }
  EXPECT_THROW(load_robot(d.write("r2.yaml", "name: x\nwheels: 6\n")), InputError);
}

// Finite but absurd values are refused, naming the field: a 1e36 m track (found by
// fuzz_robot_yaml: the tip angles became exactly 90 deg), a centre of mass at 1e-299 m,
// a robot of 1e300 or 1e-300 kg (it loaded and never moved); the edges of the ranges
// are accepted.
TEST(RobotFile, RefusesValuesOutsidePhysicalRanges) {
  TempDir d;
  const auto field_of = [&](const std::string& name, const std::string& yaml) {
    try {
      load_robot(d.write(name, yaml));
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(field_of("a.yaml", "name: x\ntrack: 1e36\n"), "track");
  EXPECT_EQ(field_of("b.yaml", "name: x\ncom_height: 1e-299\n"), "com_height");
  EXPECT_EQ(field_of("c.yaml", "name: x\ntrack: 20\n"), "(accepted)");
  EXPECT_EQ(field_of("d.yaml", "name: x\nmass: 1e300\n"), "mass");
  EXPECT_EQ(field_of("e.yaml", "name: x\nmass: 1e-300\n"), "mass");
  EXPECT_EQ(field_of("f.yaml", "name: x\nmass: 1\npayload: 10000\n"), "(accepted)");
  EXPECT_EQ(field_of("g.yaml", "name: x\nsim: {track_factor: 1e9}\n"), "sim.track_factor");
  EXPECT_EQ(field_of("h.yaml", "name: x\nmax_speed: 0\n"), "max_speed");
}
