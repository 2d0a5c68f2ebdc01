// `capbench plan --planner cap|teb|putn|uneven`: every planner through the factory, the
// same JSON fields and trajectory CSV, scores comparable across planners, and bad
// input (exit 2, one line on stderr, no output file).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_cli.hpp"

using namespace capbench::testing;

namespace {

std::string robot_file() { return source_dir() + "/worlds/robots/scout2.yaml"; }

// 12 m of flat ground with scattered trees, kept clear around (1, 6) and (11, 6).
std::string flat_trees_world(const TempDir& d) {
  return d.write("flat_trees.yaml", "name: flat_trees\nrobot: " + robot_file() +
                                        "\nterrain:\n  generator: forest\n  size: [12, 12]\n  resolution: 0.1\n"
                                        "  seed: 3\n  undulation: 0\n  mounds: 0\n  trees: 10\n  tree_spacing: 2.4\n"
                                        "  keep_clear: [[1, 6], [11, 6]]\n"
                                        "tasks:\n  - {name: default, start: [1, 6, 0], goal: [11, 6]}\n");
}

// A plane rising 10 deg towards +y: driving along +x the robot rolls by 10 deg.
std::string side_slope_world(const TempDir& d) {
  return d.write("side_slope.yaml", "name: side_slope\nrobot: " + robot_file() +
                                        "\nterrain:\n  generator: plane\n  size: [12, 12]\n  resolution: 0.1\n"
                                        "  slope_deg: 10\n  slope_azimuth_deg: 90\n");
}

struct Csv {
  std::string header;
  std::vector<std::vector<double>> rows;
};

Csv parse_csv(const std::string& text) {
  Csv c;
  std::istringstream in(text);
  std::getline(in, c.header);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(std::stod(cell));
    c.rows.push_back(row);
  }
  return c;
}

const char* kPlanners[] = {"cap", "teb", "putn", "uneven"};

}  // namespace

TEST(CliPlanBaselines, EveryPlannerPrintsTheSameFieldsAndWritesTheSameCsv) {
  TempDir d;
  const std::string world = flat_trees_world(d);
  for (const std::string p : kPlanners) {
    const std::string out = d.file(p + ".csv");
    const CliResult r = run_cli("plan " + world + " --planner " + p + " --start 1,6,0 --goal 11,6 --out " + out);
    ASSERT_EQ(r.code, 0) << p << ": " << r.err << r.out;
    EXPECT_EQ(count_lines(r.out), 1) << p;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "ok") << p;
    EXPECT_EQ(j["planner"], p);
    for (const char* f : {"poses", "duration_s", "length_m", "traversable_fraction", "min_stability_margin_rad",
                          "solve_ms", "iterations"})
      EXPECT_TRUE(j.contains(f)) << p << " lacks " << f;
    const int n = j["poses"].get<int>();
    EXPECT_GE(n, 2) << p;
    EXPECT_GT(j["length_m"].get<double>(), 0.3) << p;  // PUTN: 2 s from rest
    EXPECT_GT(j["duration_s"].get<double>(), 0.0) << p;
    EXPECT_GE(j["solve_ms"].get<double>(), 0.0) << p;
    // Flat ground: every heading traversable, the margin the robot's flat-ground one.
    EXPECT_EQ(j["traversable_fraction"].get<double>(), 1.0) << p;
    EXPECT_GT(j["min_stability_margin_rad"].get<double>(), 0.5) << p;

    const Csv csv = parse_csv(read_file(out));
    EXPECT_EQ(csv.header, "t,x,y,z,yaw,roll,pitch,H,stability_margin") << p;
    ASSERT_EQ(static_cast<int>(csv.rows.size()), n) << p;
    double min_margin = 1e9;
    for (const auto& row : csv.rows) {
      ASSERT_EQ(row.size(), 9u) << p;
      EXPECT_NEAR(row[3], 0.0, 1e-9) << p;  // z on flat ground
      EXPECT_EQ(row[7], 1.0) << p;
      min_margin = std::min(min_margin, row[8]);
    }
    EXPECT_NEAR(min_margin, j["min_stability_margin_rad"].get<double>(), 1e-8) << p;
    EXPECT_EQ(csv.rows.front()[0], 0.0) << p;
    EXPECT_NEAR(csv.rows.back()[0], j["duration_s"].get<double>(), 1e-6) << p;
    // Every plan heads for the goal.
    EXPECT_GT(csv.rows.back()[1], csv.rows.front()[1] + 0.3) << p;
  }
}

TEST(CliPlanBaselines, ScoresCompareAcrossPlannersOnASideSlope) {
  TempDir d;
  const std::string world = side_slope_world(d);
  double flat_margin = 0.0;
  {
    const std::string flat = d.write("flat.yaml", "name: flat\nrobot: " + robot_file() +
                                                      "\nterrain:\n  generator: plane\n  size: [12, 12]\n");
    const CliResult r = run_cli("plan " + flat + " --planner teb --start 2,6,0 --goal 10,6");
    ASSERT_EQ(r.code, 0) << r.err;
    flat_margin = nlohmann::json::parse(r.out)["min_stability_margin_rad"].get<double>();
  }
  std::vector<double> margins;
  for (const std::string p : {"cap", "teb"}) {
    const std::string out = d.file(p + ".csv");
    const CliResult r = run_cli("plan " + world + " --planner " + p + " --start 2,6,0 --goal 10,6 --out " + out);
    ASSERT_EQ(r.code, 0) << p << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    margins.push_back(j["min_stability_margin_rad"].get<double>());
    // Driving along +x across a 10 deg slope: roll 10 deg, no pitch, z on the plane.
    for (const auto& row : parse_csv(read_file(out)).rows) {
      EXPECT_NEAR(std::abs(row[5]), 10.0 * M_PI / 180.0, 0.02) << p;
      EXPECT_NEAR(row[6], 0.0, 0.02) << p;
    }
  }
  // Same straight heading on the same plane: the same margin, below the flat one.
  EXPECT_NEAR(margins[0], margins[1], 0.02);
  EXPECT_LT(margins[1], flat_margin - 0.05);
}

TEST(CliPlanBaselines, PresetsAndSettingsReachThePlanner) {
  TempDir d;
  const std::string world = flat_trees_world(d);
  const std::string base = "plan " + world + " --start 1,6,0 --goal 11,6";
  // A lower speed limit: the same band takes longer.
  const auto teb = nlohmann::json::parse(run_cli(base + " --planner teb").out);
  const auto slow = nlohmann::json::parse(run_cli(base + " --planner teb --set teb.v_max=0.4").out);
  EXPECT_GT(slow["duration_s"].get<double>(), teb["duration_s"].get<double>() + 1.0);
  const auto scout = nlohmann::json::parse(run_cli(base + " --planner teb --preset scout").out);
  EXPECT_EQ(teb["preset"], "default");
  EXPECT_EQ(scout["preset"], "scout");
  EXPECT_NE(scout["duration_s"], teb["duration_s"]);
  // PUTN's horizon: N + 1 poses, prefixed or not.
  const auto putn = nlohmann::json::parse(run_cli(base + " --planner putn --set putn.nmpc_horizon=6").out);
  EXPECT_EQ(putn["poses"], 7);
  const auto unprefixed = nlohmann::json::parse(run_cli(base + " --planner putn --set nmpc_horizon=6").out);
  EXPECT_EQ(unprefixed["poses"], 7);
  // Nested keys of the front ends.
  const CliResult uneven = run_cli(base + " --planner uneven --set uneven.front.step_m=0.3");
  EXPECT_EQ(uneven.code, 0) << uneven.err;
  const auto cap = nlohmann::json::parse(run_cli(base + " --planner cap --preset paper").out);
  EXPECT_EQ(cap["preset"], "paper");
}

TEST(CliPlanBaselines, PutnPlanRepeatsAcrossProcesses) {
  TempDir d;
  const std::string world = flat_trees_world(d);
  const std::string args = "plan " + world + " --planner putn --start 1,6,0 --goal 11,6 --out ";
  ASSERT_EQ(run_cli(args + d.file("a.csv")).code, 0);
  ASSERT_EQ(run_cli(args + d.file("b.csv")).code, 0);
  EXPECT_EQ(read_file(d.file("a.csv")), read_file(d.file("b.csv")));
}

TEST(CliPlanBaselines, WithAGlobalPathEveryBaselinePlans) {
  const std::string world = source_dir() + "/worlds/forest.yaml";
  for (const std::string p : {"teb", "putn", "uneven"}) {
    const CliResult r = run_cli("plan " + world + " --planner " + p + " --global hybrid_astar --start 3,15,0 --goal 25,15");
    ASSERT_EQ(r.code, 0) << p << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "ok") << p;
    EXPECT_EQ(j["global"], "hybrid_astar") << p;
  }
}

TEST(CliPlanBaselines, BadInputExitsTwoWithOneLineAndNoFile) {
  TempDir d;
  const std::string world = flat_trees_world(d);
  const std::string out = d.file("traj.csv");
  const std::string base = "plan " + world + " --start 1,6,0 --goal 11,6 --out " + out + " ";
  for (const std::string& args :
       {base + "--planner dwa", base + "--planner teb --set teb.no_such_key=1", base + "--planner teb --set nope=1",
        base + "--planner putn --set putn.nmpc_dt=-0.2", base + "--planner putn --set putn.tree.steer_m=abc",
        base + "--planner uneven --set uneven.cos_xi_min=1.5", base + "--planner uneven --set uneven.front.nope=2",
        base + "--planner teb --set cap.w_capsize=0", base + "--planner cap --set teb.w_obstacle=5",
        base + "--planner putn --preset scout", base + "--planner teb --preset fast",
        base + "--planner cap --preset heavy", base + "--planner teb --set episode.timeout_s=5",
        base + "--planner teb --set mpc.horizon=5", base + "--planner teb --set v_max",
        base + "--planner putn --global dijkstra",
        "plan " + world + " --planner uneven --start 1,6,0 --goal 40,6 --out " + out}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}
