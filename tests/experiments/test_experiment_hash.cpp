// The experiment hash identifies everything that can change an episode (issue 18): each
// field of the world, the robot and the experiment changes it, paths and prose do not;
// --resume and merge refuse a mismatch and say where the two differ; two runs into one
// folder at once are refused.
#include <gtest/gtest.h>
#include <sys/file.h>
#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/run_cli.hpp"
#include "capbench/experiments/experiment.hpp"

namespace capbench {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_cli;
using testing::TempDir;

const char* kWorld =
    "name: hill\n"
    "description: a hill\n"
    "robot: robot.yaml\n"
    "terrain: {generator: gaussian_hill, size: [8, 6], resolution: 0.1, height: 0.5, sigma: 1.2, center: [4, 4]}\n"
    "ground: {mu_longitudinal: 0.6, mu_lateral: 0.55}\n"
    "obstacles:\n"
    "  - {x: 6.0, y: 1.0, radius: 0.2, height: 4.0}\n"
    "tasks:\n"
    "  - {name: flank, start: [1.0, 2.0, 0.0], goal: [5.0, 2.0]}\n";

const char* kExperiment =
    "name: hashed\n"
    "seed: 7\n"
    "repetitions: 2\n"
    "variation: {start_xy_m: 0.05, start_yaw_rad: 0.05, map_noise_m: 0.002, imu_noise_rad: 0.001}\n"
    "settings: {episode.timeout_s: 20, sim.tip_angle_deg: 60, mpc.q_xy: 10}\n"
    "worlds:\n  - {file: world.yaml}\n"
    "global_sources:\n  - {source: hybrid_astar, set: {step_m: 0.5}}\n"
    "planners:\n  - {planner: cap, set: {cap.w_capsize: 10}}\n";

std::string robot_text() { return read_file(testing::source_dir() + "/worlds/robots/scout2.yaml"); }

// Loads the three files from a fresh folder and returns the experiment's hash.
std::string hash_of(const std::string& world, const std::string& robot, const std::string& experiment) {
  TempDir d;
  d.write("world.yaml", world);
  d.write("robot.yaml", robot);
  return load_experiment(d.write("e.yaml", experiment)).hash();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) text.replace(p, from.size(), to);
  return text;
}

// Every numeric leaf of a YAML mapping, as (dotted key, value).
void numeric_leaves(const YAML::Node& n, const std::string& prefix, std::vector<std::pair<std::string, double>>& out) {
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = prefix.empty() ? it->first.Scalar() : prefix + "." + it->first.Scalar();
    if (it->second.IsMap()) {
      numeric_leaves(it->second, key, out);
    } else if (it->second.IsScalar()) {
      try {
        out.emplace_back(key, it->second.as<double>());
      } catch (const YAML::Exception&) {
      }
    }
  }
}

std::string with_robot_value(const std::string& key, double value) {
  YAML::Node root = YAML::Load(robot_text());
  const auto dot = key.find('.');
  if (dot == std::string::npos) root[key] = value;
  else root[key.substr(0, dot)][key.substr(dot + 1)] = value;
  YAML::Emitter e;
  e << root;
  return e.c_str();
}

TEST(ExperimentHash, IsStableAndIndependentOfPathsAndProse) {
  const std::string h = hash_of(kWorld, robot_text(), kExperiment);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(hash_of(kWorld, robot_text(), kExperiment), h) << "another folder, same content";
  EXPECT_EQ(hash_of(replaced(kWorld, "a hill", "another hill"), robot_text(), kExperiment), h)
      << "a world's description cannot change an episode";
}

TEST(ExperimentHash, ChangesWithEveryFieldOfTheWorld) {
  const std::string h = hash_of(kWorld, robot_text(), kExperiment);
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"height: 0.5", "height: 0.51"},      // terrain heights (a content hash of the grid)
      {"sigma: 1.2", "sigma: 1.25"},        //
      {"resolution: 0.1", "resolution: 0.05"},
      {"size: [8, 6]", "size: [8, 7]"},
      {"center: [4, 4]", "center: [4, 4.1]"},
      {"x: 6.0", "x: 6.1"},                 // the tree
      {"y: 1.0", "y: 1.1"},
      {"radius: 0.2", "radius: 0.25"},
      {"height: 4.0", "height: 4.5"},
      {"  - {x: 6.0", "  - {x: 7.0, y: 5.0}\n  - {x: 6.0"},  // one more tree
      {"start: [1.0, 2.0, 0.0]", "start: [1.0, 2.1, 0.0]"},
      {"start: [1.0, 2.0, 0.0]", "start: [1.0, 2.0, 0.1]"},
      {"goal: [5.0, 2.0]", "goal: [5.0, 2.2]"},
      {"goal: [5.0, 2.0]", "goal: [5.0, 2.0, 1.0]"},
      {"name: flank", "name: side"},
      {"mu_longitudinal: 0.6", "mu_longitudinal: 0.65"},  // the ground's friction
      {"mu_lateral: 0.55", "mu_lateral: 0.5"},
  };
  std::set<std::string> seen = {h};
  for (const auto& [from, to] : edits) {
    SCOPED_TRACE(from + " -> " + to);
    const std::string h2 = hash_of(replaced(kWorld, from, to), robot_text(), kExperiment);
    EXPECT_NE(h2, h);
    seen.insert(h2);
  }
  EXPECT_EQ(seen.size(), edits.size() + 1) << "two different worlds share a hash";
}

TEST(ExperimentHash, ChangesWithEveryRobotParameter) {
  const std::string h = hash_of(kWorld, robot_text(), kExperiment);
  std::vector<std::pair<std::string, double>> leaves;
  numeric_leaves(YAML::Load(robot_text()), "", leaves);
  ASSERT_GE(leaves.size(), 25u);
  for (const auto& [key, v] : leaves) {
    SCOPED_TRACE(key);
    const double changed = v == 0.0 ? 0.5 : v * 1.05;  // a small change that stays valid
    EXPECT_NE(hash_of(kWorld, with_robot_value(key, changed), kExperiment), h);
  }
}

TEST(ExperimentHash, ChangesWithEverySettingOfTheExperiment) {
  const std::string h = hash_of(kWorld, robot_text(), kExperiment);
  const std::vector<std::pair<std::string, std::string>> edits = {
      {"seed: 7", "seed: 8"},
      {"repetitions: 2", "repetitions: 3"},
      {"start_xy_m: 0.05", "start_xy_m: 0.06"},
      {"start_yaw_rad: 0.05", "start_yaw_rad: 0.06"},
      {"map_noise_m: 0.002", "map_noise_m: 0.003"},
      {"imu_noise_rad: 0.001", "imu_noise_rad: 0.002"},
      {"episode.timeout_s: 20", "episode.timeout_s: 21"},
      {"sim.tip_angle_deg: 60", "sim.tip_angle_deg: 61"},
      {"mpc.q_xy: 10", "mpc.q_xy: 11"},
      {"mpc.q_xy: 10}", "mpc.q_xy: 10, ground.mu_lateral: 0.5}"},  // overrides the world's
      {"step_m: 0.5", "step_m: 0.6"},
      {"cap.w_capsize: 10", "cap.w_capsize: 11"},
      {"{planner: cap,", "{planner: cap, name: cap2,"},
      {"{source: hybrid_astar,", "{source: hybrid_astar, name: ha,"},
  };
  for (const auto& [from, to] : edits) {
    SCOPED_TRACE(from + " -> " + to);
    EXPECT_NE(hash_of(kWorld, robot_text(), replaced(kExperiment, from, to)), h);
  }
}

TEST(ExperimentHash, FirstDifferenceNamesThePath) {
  const auto a = nlohmann::ordered_json::parse(R"({"w": [{"robot": {"mass": 62}, "n": 1}], "s": 2})");
  auto b = a;
  EXPECT_EQ(first_difference(a, b), "");
  b["w"][0]["robot"]["mass"] = 63;
  EXPECT_EQ(first_difference(a, b), "w[0].robot.mass");
  b = a;
  b["extra"] = 1;
  EXPECT_EQ(first_difference(a, b), "extra");
  b = a;
  b["w"].push_back(1);
  EXPECT_EQ(first_difference(a, b), "w");
}

// A one-episode run of the files in `d` into `out`.
testing::CliResult run_into(const TempDir& d, const std::string& out, const std::string& extra = "") {
  return run_cli("run " + d.file("e.yaml") + " --out " + out + " --jobs 1 --quiet --no-table " + extra);
}

const char* kOneEpisode =
    "name: one\nseed: 1\nrepetitions: 1\nsettings: {episode.timeout_s: 1}\n"
    "worlds:\n  - {file: world.yaml}\nglobal_sources:\n  - {source: none}\nplanners:\n  - {planner: cap}\n";

TEST(ExperimentHash, ResumeAndMergeRefuseAChangedRobotNamingTheField) {
  TempDir d, out;
  d.write("world.yaml", kWorld);
  d.write("robot.yaml", robot_text());
  d.write("e.yaml", kOneEpisode);
  const std::string a = out.file("a"), b = out.file("b"), m = out.file("m");
  auto r = run_into(d, a);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string summary_before = read_file(a + "/run.json");

  d.write("robot.yaml", replaced(robot_text(), "mass: 62.0", "mass: 68.0"));
  r = run_into(d, a, "--resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("worlds[0].robot.mass"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(a + "/run.json"), summary_before) << "a refused resume changed the run";

  r = run_into(d, b);
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli("merge " + a + " " + b + " --out " + m);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("refusing to merge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("worlds[0].robot.mass"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(m + "/run.json"));

  // The terrain itself, by content: the same names and grid, other heights.
  d.write("robot.yaml", robot_text());
  d.write("world.yaml", replaced(kWorld, "height: 0.5", "height: 0.6"));
  r = run_into(d, a, "--resume");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("worlds[0].terrain.content_hash"), std::string::npos) << r.err;
}

// A result records no path of the machine it ran on: world and robot files relative to
// the experiment file, from which they resolve.
TEST(ExperimentRecord, PathsAreRelativeToTheExperimentFile) {
  TempDir d, out;
  fs::create_directories(d.file("robots"));
  d.write("world.yaml", replaced(kWorld, "robot: robot.yaml", "robot: robots/scout.yaml"));
  d.write("robots/scout.yaml", robot_text());
  d.write("e.yaml", kOneEpisode);
  ASSERT_EQ(run_into(d, out.file("r")).code, 0);
  for (const auto& e : fs::directory_iterator(out.file("r") + "/episodes")) {
    const auto j = nlohmann::ordered_json::parse(read_file((e.path() / "summary.json").string()));
    EXPECT_EQ(j["world_file"], "world.yaml");
    EXPECT_EQ(j["config"]["robot"]["file"], "robots/scout.yaml");
  }
  const auto run = nlohmann::ordered_json::parse(read_file(out.file("r") + "/run.json"));
  EXPECT_FALSE(fs::path(run["experiment_file"].get<std::string>()).is_absolute()) << run["experiment_file"];
}

// Two `capbench run` into the same folder at once: the second is refused while the
// first holds the folder's lock, and the first finishes every episode once.
TEST(OutputFolderLock, ASecondConcurrentRunIsRefused) {
  TempDir d, out;
  d.write("world.yaml", kWorld);
  d.write("robot.yaml", robot_text());
  d.write("e.yaml", replaced(kOneEpisode, "repetitions: 1\nsettings: {episode.timeout_s: 1}",
                             "repetitions: 6\nsettings: {episode.timeout_s: 15}"));
  const std::string dir = out.file("run");
  const std::string first = std::string(CAPBENCH_CLI_PATH) + " run " + d.file("e.yaml") + " --out " + dir +
                            " --jobs 1 --quiet --no-table 2>&1";
  FILE* p = ::popen(first.c_str(), "r");
  ASSERT_NE(p, nullptr);
  // Wait until the first run holds the lock (a lock we cannot take).
  bool held = false;
  for (int k = 0; k < 600 && !held; ++k) {
    const int fd = ::open((dir + "/.capbench.lock").c_str(), O_RDONLY);
    if (fd >= 0) {
      held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
      ::close(fd);
    }
    if (!held) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(held) << "the first run never took the lock";
  const auto second = run_into(d, dir);
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_NE(second.err.find("being written by another capbench process"), std::string::npos) << second.err;
  EXPECT_EQ(testing::count_lines(second.err), 1) << second.err;
  std::string first_out;
  char buf[4096];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) first_out.append(buf, got);
  EXPECT_EQ(::pclose(p), 0) << first_out;
  std::size_t episodes = 0;
  for (const auto& e : fs::directory_iterator(dir + "/episodes")) episodes += fs::exists(e.path() / "summary.json");
  EXPECT_EQ(episodes, 6u);
  // Once the first has finished, the folder is free again (and holds its episodes).
  const auto third = run_into(d, dir, "--resume");
  EXPECT_EQ(third.code, 0) << third.err;
}

}  // namespace
}  // namespace capbench
