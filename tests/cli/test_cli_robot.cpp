// `capbench robot info` on the built-in Scout (YAML) and the Husky (URDF), bad URDFs
// through the real binary, the data folder an installed capbench uses, and an episode
// on a world file that names no robot.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"

using namespace capbench::testing;
namespace fs = std::filesystem;

namespace {

std::string robots() { return source_dir() + "/worlds/robots"; }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(CliRobotInfo, BuiltInScoutFromYaml) {
  const CliResult r = run_cli("robot info");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(contains(r.out, "robot scout2: " + fs::path(robots() + "/scout2.yaml").lexically_normal().string()))
      << r.out;
  EXPECT_TRUE(contains(r.out, "roll   39.79 deg = atan((track / 2) / com_height) = atan(0.2915 / 0.35)")) << r.out;
  EXPECT_TRUE(contains(r.out, "pitch  35.43 deg")) << r.out;
  EXPECT_FALSE(contains(r.out, "urdf")) << r.out;
  EXPECT_TRUE(contains(r.out, "chassis inertia about the centre of mass, as the simulator uses it (from box:")) << r.out;

  const CliResult j = run_cli("robot info " + robots() + "/scout2.yaml --json");
  ASSERT_EQ(j.code, 0) << j.err;
  const auto o = nlohmann::json::parse(j.out);
  EXPECT_TRUE(o["urdf"].is_null());
  EXPECT_EQ(o["robot"]["track"], 0.583);
  EXPECT_EQ(o["robot"]["sim"]["wheel_peak_torque"], 51.5);
  EXPECT_EQ(o["units"]["track"], "m");
  EXPECT_EQ(o["units"]["sim.wheel_peak_power"], "W");
  EXPECT_NEAR(o["tip_angles"]["roll_deg"].get<double>(), std::atan(0.2915 / 0.35) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(o["tip_angles"]["pitch_rad"].get<double>(), std::atan(0.249 / 0.35), 1e-12);
  // Every key of the robot file, with its unit and its source: all the file's here.
  EXPECT_EQ(o["units"].size(), o["from"].size());
  EXPECT_GE(o["from"].size(), 28u);
  for (const auto& [key, from] : o["from"].items()) EXPECT_EQ(from, "file") << key;
  // A solid box's: 62 kg, 0.93 x 0.699 x 0.348 m, the centre of mass 0.176 m above its middle.
  EXPECT_EQ(o["inertia"]["source"], "box");
  EXPECT_NEAR(o["inertia"]["kg_m2"][0].get<double>(), 62 * (0.699 * 0.699 + 0.348 * 0.348) / 12 + 62 * 0.176 * 0.176,
              1e-9);
  EXPECT_EQ(o["inertia"]["kg_m2"][3], 0.0);
}

TEST(CliRobotInfo, HuskyFromUrdf) {
  const CliResult r = run_cli("robot info husky");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "urdf: " + fs::path(robots() + "/husky.urdf").lexically_normal().string())) << r.out;
  EXPECT_TRUE(contains(r.out, "roll   55.90 deg")) << r.out;
  EXPECT_TRUE(contains(r.out, "pitch  53.72 deg")) << r.out;
  EXPECT_TRUE(contains(r.out, "inertia about the centre of mass, as the simulator uses it (from urdf:")) << r.out;
  EXPECT_TRUE(contains(r.out, "ixx 2.19674, iyy 4.28648, izz 5.88106, ixy 0, ixz 0, iyz 0")) << r.out;

  const CliResult j = run_cli("robot info " + robots() + "/husky.yaml --json");
  ASSERT_EQ(j.code, 0) << j.err;
  const auto o = nlohmann::json::parse(j.out);
  EXPECT_EQ(o["robot"]["name"], "husky");
  EXPECT_NEAR(o["robot"]["track"].get<double>(), 0.555, 1e-12);
  EXPECT_NEAR(o["robot"]["mass"].get<double>(), 50.0, 1e-9);
  for (const char* k : {"track", "wheelbase", "wheel_radius", "wheel_width", "body_length", "body_width", "body_height",
                        "ground_clearance", "mass", "com_height"})
    EXPECT_EQ(o["from"][k], "urdf") << k;
  for (const char* k : {"name", "max_speed", "max_yaw_rate", "sim.wheel_peak_torque", "sim.friction_stick_length"})
    EXPECT_EQ(o["from"][k], "file") << k;
  EXPECT_EQ(o["urdf_model"]["base_link"], "base_link");
  EXPECT_EQ(o["urdf_model"]["wheel_joints"][3], "rear_right_wheel");
  EXPECT_EQ(o["urdf_model"]["inertia_kg_m2"].size(), 6u);
  EXPECT_EQ(o["urdf_model"]["urdf_hash"].get<std::string>().size(), 16u);
  EXPECT_EQ(o["inertia"]["source"], "urdf");
  EXPECT_EQ(o["inertia"]["kg_m2"], o["urdf_model"]["inertia_kg_m2"]);  // no payload
}

// An episode of the Husky records its URDF (as the robot file names it, with the hash of
// its bytes) and the URDF's inertia tensor beside the settings, and replays from that
// record alone, byte for byte, with the URDF gone: the URDF, like the robot file, is
// provenance, not read again.
TEST(CliRobotInfo, HuskyEpisodeRecordsItsUrdfAndReplaysWithoutIt) {
  TempDir d;
  d.write("husky.yaml", read_file(robots() + "/husky.yaml"));
  const std::string urdf = d.write("husky.urdf", read_file(robots() + "/husky.urdf"));
  const std::string world = d.write("flat.yaml",
                                    "name: flat\nrobot: husky.yaml\n"
                                    "terrain: {generator: plane, size: [12, 8], resolution: 0.1}\n"
                                    "tasks:\n  - {name: default, start: [2, 4, 0], goal: [6, 4]}\n");
  const CliResult a = run_cli("episode " + world + " --planner cap --timeout 3 --out " + d.file("a"));
  ASSERT_EQ(a.code, 0) << a.err;
  const auto ja = nlohmann::json::parse(read_file(d.file("a/summary.json")));
  const auto& robot = ja["config"]["robot"];
  EXPECT_EQ(robot["file"], "husky.yaml");
  EXPECT_EQ(robot["urdf"], "husky.urdf");
  const auto info = nlohmann::json::parse(run_cli("robot info " + d.file("husky.yaml") + " --json").out);
  EXPECT_EQ(robot["urdf_hash"], info["urdf_model"]["urdf_hash"]);
  EXPECT_EQ(robot["inertia"], info["inertia"]["kg_m2"]);
  EXPECT_GT(ja["metrics"]["path_length_m"].get<double>(), 0.5);

  fs::remove(urdf);
  const CliResult b = run_cli("episode --replay " + d.file("a/summary.json") + " --out " + d.file("b"));
  ASSERT_EQ(b.code, 0) << b.err;
  // The replay's summary is the episode's apart from wall-clock figures.
  const auto comparable = [](nlohmann::json j) {
    for (const char* key : {"timing", "git_revision", "world_file"}) j.erase(key);
    return j;
  };
  EXPECT_EQ(comparable(ja), comparable(nlohmann::json::parse(read_file(d.file("b/summary.json")))));
  EXPECT_EQ(read_file(d.file("a/timeseries.csv")), read_file(d.file("b/timeseries.csv")));

  // A record whose tensor is no rigid body's is bad input, named.
  auto bad = nlohmann::json::parse(read_file(d.file("a/summary.json")));
  bad["config"]["robot"]["inertia"][2] = 100.0;
  const std::string bad_file = d.write("bad.json", bad.dump());
  const CliResult c = run_cli("episode --replay " + bad_file + " " + world + " --out " + d.file("c"));
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(count_lines(c.err), 1) << c.err;
  EXPECT_TRUE(contains(c.err, bad_file + ": config.robot.inertia: is not a rigid body's inertia")) << c.err;
}

// Bad URDFs: one line naming the file and the field, exit 2 (more in tests/data/bad).
TEST(CliRobotInfo, BadUrdfIsOneLineAndExitTwo) {
  TempDir d;
  std::string urdf = read_file(robots() + "/husky.urdf");
  const std::size_t a = urdf.find("  <link name=\"rear_right_wheel_link\">"), b = urdf.find("</robot>");
  ASSERT_NE(a, std::string::npos);
  d.write("three.urdf", urdf.substr(0, a) + urdf.substr(b));
  CliResult r = run_cli("robot info " + d.write("three.yaml", "urdf: three.urdf\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(contains(r.err, d.file("three.urdf") + ": wheel joints: found 3")) << r.err;
  EXPECT_TRUE(r.out.empty());

  d.write("junk.urdf", "\x89PNG not XML at all");
  r = run_cli("robot info " + d.write("junk.yaml", "urdf: junk.urdf\n"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(contains(r.err, d.file("junk.urdf") + ": not a valid URDF")) << r.err;

  r = run_cli("robot info tank");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(contains(r.err, "<cli>: FILE: no built-in robot 'tank'")) << r.err;
}

// CAPBENCH_DATA_DIR, and an installed layout (<prefix>/bin/capbench beside
// <prefix>/share/capbench/robots), move where the built-in robots come from.
TEST(CliRobotInfo, DataFolderOfAnInstalledCapbench) {
  TempDir d;
  fs::create_directories(d.file("share/capbench/robots"));
  const std::string moved = read_file(robots() + "/scout2.yaml");
  d.write("share/capbench/robots/scout2.yaml", "# moved\n" + moved);
  CliResult r = run_command("CAPBENCH_DATA_DIR=" + d.file("share/capbench") + " " + CAPBENCH_CLI_PATH + " robot info");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "robot scout2: " + d.file("share/capbench/robots/scout2.yaml"))) << r.out;

  // The binary itself in <prefix>/bin: a hard link where the file system allows, a copy
  // otherwise (/proc/self/exe resolves symbolic links).
  fs::create_directories(d.file("bin"));
  std::error_code ec;
  fs::create_hard_link(CAPBENCH_CLI_PATH, d.file("bin/capbench"), ec);
  if (ec) fs::copy_file(CAPBENCH_CLI_PATH, d.file("bin/capbench"));
  r = run_command(d.file("bin/capbench") + " robot info --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["file"], d.file("share/capbench/robots/scout2.yaml"));
}

// A new user's first world: a file in an empty folder, no robot named, no robots/ beside it.
TEST(CliRobotInfo, EpisodeOnAWorldThatNamesNoRobot) {
  TempDir d;
  const std::string world = d.write("first.yaml",
                                    "name: first\n"
                                    "terrain: {generator: plane, size: [12, 8], resolution: 0.1}\n"
                                    "tasks:\n  - {name: default, start: [2, 4, 0], goal: [6, 4]}\n");
  const CliResult r = run_cli("episode " + world + " --planner cap --out " + d.file("out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "reached");
  // The resolved robot file is recorded as before: relative to the world's folder.
  const std::string file = j["config"]["robot"]["file"].get<std::string>();
  EXPECT_EQ((fs::path(d.path()) / file).lexically_normal(), fs::path(robots() + "/scout2.yaml").lexically_normal())
      << file;
  EXPECT_EQ(j["config"]["robot"]["name"], "scout2");
  EXPECT_EQ(j["config"]["robot"]["track"], 0.583);
}
