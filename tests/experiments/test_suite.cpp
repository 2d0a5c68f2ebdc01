// `capbench suite generate`: the suite's worlds and tasks are deterministic, every task
// passes the route check (re-run here, independently of the generator's own search
// state), worlds are train or test by seed, the test seeds are in no tuning file, and
// bad input is one line with nothing written. A tiny suite run shows the labels in the
// summaries and the tables per split and difficulty bin.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../support/run_cli.hpp"
#include "capbench/experiments/suite.hpp"
#include "capbench/worlds/route_check.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_cli;
using testing::source_dir;
using testing::TempDir;

// Every file under `dir`, relative path -> bytes.
std::map<std::string, std::string> tree_of(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = read_file(e.path().string());
  return out;
}

// Checks every world and task of a generated suite against its manifest and the route
// check (void, for gtest's ASSERTs; the manifest is read by the caller).
void check_suite(const fs::path& dir, int worlds, int tasks_per_world, double len_lo, double len_hi) {
  const nlohmann::json m = nlohmann::json::parse(read_file((dir / "suite.json").string()));
  EXPECT_EQ(static_cast<int>(m["worlds"].size()), worlds);
  const double test_fraction = m["test_fraction"].get<double>();
  std::set<std::uint64_t> seeds;
  for (const auto& wj : m["worlds"]) {
    const World w = load_world((dir / wj["file"].get<std::string>()).string());
    const std::uint64_t seed = wj["seed"].get<std::uint64_t>();
    EXPECT_TRUE(seeds.insert(seed).second) << "seed repeated: " << seed;
    ASSERT_TRUE(w.suite) << w.name;
    EXPECT_EQ(w.suite->split, split_of_seed(seed, test_fraction)) << w.name;
    EXPECT_EQ(w.suite->split, wj["split"].get<std::string>());
    EXPECT_EQ(w.suite->family, wj["family"].get<std::string>());
    EXPECT_EQ(static_cast<int>(w.tasks.size()), tasks_per_world) << w.name;
    const TerrainMap map(w.mapped_heights());
    for (const Task& t : w.tasks) {
      const double len = std::hypot(t.goal_x - t.start.x, t.goal_y - t.start.y);
      EXPECT_GE(len, len_lo - 0.011) << w.name << " " << t.name;
      EXPECT_LE(len, len_hi + 0.011) << w.name << " " << t.name;
      const RouteCheck rc = check_route(map, {t.start.x, t.start.y}, {t.goal_x, t.goal_y});
      EXPECT_TRUE(rc.found) << w.name << " " << t.name << ": " << rc.why;
      ASSERT_TRUE(t.difficulty) << w.name << " " << t.name;
      EXPECT_NEAR(t.difficulty->detour_ratio, rc.detour_ratio, 5e-4);
      EXPECT_NEAR(t.difficulty->straight_max_slope_deg, rc.straight_max_slope_deg, 5e-3);
      EXPECT_EQ(t.difficulty->bin, difficulty_bin(t.difficulty->straight_max_slope_deg, t.difficulty->detour_ratio));
      // The robot is placed heading for the goal.
      EXPECT_NEAR(t.start.yaw, std::atan2(t.goal_y - t.start.y, t.goal_x - t.start.x), 5e-4);
    }
  }
}

nlohmann::json manifest_of(const std::string& dir) {
  return nlohmann::json::parse(read_file((fs::path(dir) / "suite.json").string()));
}

std::string suite_file(TempDir& d, const std::string& body) {
  return d.write("s.yaml", "name: tiny\nseed: 3\nrobot: " + source_dir() + "/worlds/robots/scout2.yaml\n" + body);
}

const std::string kTinyFamilies =
    "tasks_per_world: 1\n"
    "task_length_m: [12, 14]\n"
    "size: [20, 20]\n"
    "families:\n"
    "  - {name: craters, worlds: 2, terrain: {generator: craters}, ranges: {crater_depth: [0.3, 0.6]},"
    " int_ranges: {craters: [2, 4]}}\n"
    "  - {name: mix, worlds: 1, terrain: {generator: mixture, components: [{generator: terraces},"
    " {generator: forest, trees: 10, undulation: 0}]}, ranges: {\"components[0].step_run\": [1.0, 2.0]}}\n";
const std::string kTinyExperiment =
    "experiment:\n"
    "  seed: 1\n"
    "  repetitions: 1\n"
    "  settings: {episode.timeout_s: 2}\n"
    "  global_sources: [{source: none}]\n"
    "  planners: [{planner: cap}, {planner: teb}]\n";

TEST(Suite, GenerateIsDeterministicAndEveryTaskPassesTheRouteCheck) {
  TempDir d;
  const std::string file = source_dir() + "/suites/rough-small.yaml";
  // Two folders at the same depth: the worlds name the robot relative to themselves.
  const auto a = run_cli("suite generate " + file + " --out " + d.file("a") + " --quiet");
  ASSERT_EQ(a.code, 0) << a.err;
  const auto b = run_cli("suite generate " + file + " --out " + d.file("b"));
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(tree_of(d.file("a")), tree_of(d.file("b")));
  EXPECT_EQ(testing::count_lines(b.err), 12) << b.err;  // a progress line per world
  check_suite(d.file("a"), 12, 2, 12, 25);
  const nlohmann::json m = manifest_of(d.file("a"));
  // Two of each family, in the base suite's order.
  std::map<std::string, int> per_family;
  for (const auto& w : m["worlds"]) ++per_family[w["family"].get<std::string>()];
  for (const char* f : {"hills", "forest", "craters", "ridges", "terraces", "crater_forest"}) EXPECT_EQ(per_family[f], 2) << f;
  // The experiments: every world, and the train worlds alone.
  const std::string all = read_file(d.file("a/experiment.yaml")), train = read_file(d.file("a/train.yaml"));
  for (const auto& w : m["worlds"]) {
    const std::string line = "{file: " + w["file"].get<std::string>() + ", tasks: [t0, t1]}";
    EXPECT_NE(all.find(line), std::string::npos) << line;
    EXPECT_EQ(train.find(line) != std::string::npos, w["split"] == "train") << line;
  }
  const auto dry = run_cli("run " + d.file("a/experiment.yaml") + " --out " + d.file("r") + " --dry-run");
  EXPECT_EQ(dry.code, 0) << dry.err;
}

// The default suite: 100 worlds x 5 tasks of 12-25 m, each proved by the route check,
// about half of them test worlds, and no test world's seed in a tuning file.
TEST(Suite, TheDefaultSuiteHoldsItsCountsAndItsTestSeedsAreInNoTuningFile) {
  TempDir d;
  const auto g = run_cli("suite generate " + source_dir() + "/suites/rough.yaml --out " + d.file("rough") + " --quiet");
  ASSERT_EQ(g.code, 0) << g.err;
  check_suite(d.file("rough"), 100, 5, 12, 25);
  const nlohmann::json m = manifest_of(d.file("rough"));
  std::vector<std::string> test_seeds;
  for (const auto& w : m["worlds"])
    if (w["split"] == "test") test_seeds.push_back(std::to_string(w["seed"].get<std::uint64_t>()));
  EXPECT_GT(test_seeds.size(), 30u);
  EXPECT_LT(test_seeds.size(), 70u);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(source_dir() + "/experiments/tuning")) {
    if (!e.is_regular_file()) continue;
    ++files;
    const std::string text = read_file(e.path().string());
    for (const auto& s : test_seeds) EXPECT_EQ(text.find(s), std::string::npos) << e.path() << " holds test seed " << s;
    EXPECT_EQ(text.find("suite:"), std::string::npos) << e.path() << ": tuning on suite worlds must use train.yaml";
  }
  EXPECT_GT(files, 1);
}

TEST(Suite, BadInputIsOneLineNamingTheFieldAndWritesNothing) {
  TempDir d;
  const auto fails = [&](const std::string& body, const std::string& field) {
    const std::string f = suite_file(d, body);
    const auto r = run_cli("suite generate " + f + " --out " + d.file("out"));
    EXPECT_EQ(r.code, 2) << body << r.err;
    EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << "expected " << field << " in: " << r.err;
    EXPECT_FALSE(fs::exists(d.file("out")));
    for (const auto& e : fs::directory_iterator(d.path()))
      EXPECT_EQ(e.path().filename().string().rfind(".tmp-suite", 0), std::string::npos) << "left " << e.path();
  };
  fails(kTinyFamilies + kTinyExperiment + "colour: red\n", "colour");
  fails("families: [{name: a, worlds: 1, terrain: {generator: craters}, ranges: {crater_depth: [1, 0]}}]\n" +
            kTinyExperiment,
        "families[0].ranges.crater_depth");
  fails("families: [{name: a, worlds: 1, terrain: {generator: craters}, ranges: {craterz: [1, 2]}}]\n" +
            kTinyExperiment,
        "families[0].terrain");
  fails("families: [{name: a, worlds: 1, terrain: {generator: craters, seed: 4}}]\n" + kTinyExperiment,
        "families[0].terrain.seed");
  fails("families: [{name: a, worlds: 1, terrain: {generator: mixture, components: [{generator: plane}]},"
        " ranges: {\"components[3].slope_deg\": [1, 2]}}]\n" + kTinyExperiment,
        "families[0].ranges");
  fails(kTinyFamilies + "experiment: {split: some, repetitions: 1, global_sources: [{source: none}], planners: [{planner: cap}]}\n",
        "experiment.split");
  fails(kTinyFamilies + "experiment: {repetitions: 1, global_sources: [{source: none}], planners: [{planner: nope}]}\n", "experiment");
  // A terrain no task can be drawn on: a 60 deg plane.
  fails("tasks_per_world: 1\nsize: [20, 20]\nfamilies: [{name: wall, worlds: 1, terrain: {generator: plane, "
        "slope_deg: 60}}]\n" + kTinyExperiment,
        "families[0]");
  // An output folder that holds something is left as it was.
  fs::create_directories(d.file("full"));
  d.write("full/keep.txt", "mine");
  const auto r = run_cli("suite generate " + suite_file(d, kTinyFamilies + kTinyExperiment) + " --out " + d.file("full"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(d.file("full/keep.txt")), "mine");
}

TEST(Suite, EpisodesCarryTheLabelsAndTheTableIsBinnedBySplitAndDifficulty) {
  TempDir d;
  const std::string f = suite_file(d, kTinyFamilies + "test_fraction: 0.5\n" + kTinyExperiment);
  const auto g = run_cli("suite generate " + f + " --out " + d.file("s") + " --quiet");
  ASSERT_EQ(g.code, 0) << g.err;
  const auto run = run_cli("run " + d.file("s/experiment.yaml") + " --out " + d.file("run") + " --no-table --quiet");
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json m = nlohmann::json::parse(read_file(d.file("s/suite.json")));
  std::map<std::string, int> splits, bins;
  for (const auto& w : m["worlds"]) {
    ++splits[w["split"].get<std::string>()];
    for (const auto& t : w["tasks"]) ++bins[t["bin"].get<std::string>()];
    for (const char* p : {"cap", "teb"}) {
      const std::string id = w["name"].get<std::string>() + "__t0__none__" + p + "__r00";
      const auto s = nlohmann::json::parse(read_file(d.file("run/episodes/" + id + "/summary.json")));
      EXPECT_EQ(s["suite"]["split"], w["split"]);
      EXPECT_EQ(s["suite"]["family"], w["family"]);
      EXPECT_EQ(s["suite"]["difficulty"]["bin"], w["tasks"][0]["bin"]);
      EXPECT_DOUBLE_EQ(s["suite"]["difficulty"]["detour_ratio"].get<double>(), w["tasks"][0]["detour_ratio"].get<double>());
    }
  }
  const auto csv = run_cli("table " + d.file("run") + " --format csv");
  ASSERT_EQ(csv.code, 0) << csv.err;
  // One row per (group, planner): its episodes are its scenes' episodes.
  for (const auto& [sp, n] : splits)
    for (const char* p : {"cap", "teb"})
      EXPECT_NE(csv.out.find("(split)," + sp + ",none,none," + p + "," + p + "," + std::to_string(n) + ","), std::string::npos)
          << sp << " " << p << "\n" << csv.out;
  for (const auto& [bin, n] : bins)
    EXPECT_NE(csv.out.find("(difficulty)," + bin + ",none,none,cap,cap," + std::to_string(n) + ","), std::string::npos)
        << bin << "\n" << csv.out;
  const auto pairs = run_cli("table " + d.file("run") + " --format csv-pairs");
  ASSERT_EQ(pairs.code, 0) << pairs.err;
  EXPECT_NE(pairs.out.find("(all),(all),none,cap,teb,3,"), std::string::npos) << pairs.out;
  const auto md = run_cli("table " + d.file("run"));
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("worlds, pooled over"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("tasks, pooled over"), std::string::npos) << md.out;
}

}  // namespace
}  // namespace capbench
