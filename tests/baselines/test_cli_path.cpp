#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"

using namespace capbench::testing;

namespace {
std::string world(const std::string& name) { return source_dir() + "/worlds/" + name; }
}  // namespace

TEST(CliPath, HybridAStarOnHillinessPrintsJsonAndWritesCsv) {
  TempDir d;
  const std::string out = d.file("path.csv");
  const CliResult r = run_cli("path " + world("hilliness.yaml") + " --source hybrid_astar --task default --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["source"], "hybrid_astar");
  EXPECT_LT(j["max_slope_deg"].get<double>(), 40.0);
  EXPECT_GT(j["length_m"].get<double>(), j["straight_line_m"].get<double>());
  EXPECT_GE(j["solve_ms"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("min_clearance_m"));
  // The robot standing on the path (path_attitude): it tilts, and less than the faces.
  EXPECT_GT(j["max_pitch_deg"].get<double>(), 0.0);
  EXPECT_GT(j["max_roll_deg"].get<double>(), 0.0);
  EXPECT_LT(j["max_pitch_deg"].get<double>(), 40.0);
  EXPECT_LT(j["max_roll_deg"].get<double>(), 40.0);
  const std::string csv = read_file(out);
  EXPECT_EQ(csv.rfind("x,y,yaw,z,slope_deg\n", 0), 0u);
  EXPECT_EQ(count_lines(csv), j["poses"].get<int>() + 1);
}

TEST(CliPath, PfRrtRepeatsAcrossProcesses) {
  TempDir d;
  const std::string args = "path " + world("forest.yaml") + " --source pf_rrt --seed 7 --param iterations=1500 --out ";
  const CliResult a = run_cli(args + d.file("a.csv"));
  const CliResult b = run_cli(args + d.file("b.csv"));
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["footprint_collisions"], 0);
  EXPECT_EQ(read_file(d.file("a.csv")), read_file(d.file("b.csv")));
  // The capbench preset is another planner: another path.
  const CliResult c = run_cli(args + d.file("c.csv") + " --param preset=capbench");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(read_file(d.file("a.csv")), read_file(d.file("c.csv")));
}

TEST(CliPath, BadInputExitsTwoWithOneLineAndNoFile) {
  TempDir d;
  const std::string out = d.file("path.csv");
  for (const std::string& args :
       {"path " + world("hilliness.yaml") + " --source dijkstra --out " + out,
        "path " + world("hilliness.yaml") + " --source none --out " + out,
        "path " + world("hilliness.yaml") + " --source hybrid_astar --task nope --out " + out,
        "path " + world("hilliness.yaml") + " --source hybrid_astar --start 80,3,0 --out " + out,
        "path " + world("hilliness.yaml") + " --source pf_rrt --goal 3,-9 --out " + out,
        "path " + world("hilliness.yaml") + " --source pf_rrt --param steer_m=-2 --out " + out,
        "path " + world("hilliness.yaml") + " --source pf_rrt --param preset=ompl --out " + out,
        "path " + world("hilliness.yaml") + " --source pf_rrt --param edge_check=none --out " + out,
        "path /no/such.yaml --source pf_rrt --out " + out}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

TEST(CliPath, StartInsideATreeReportsInfeasibleStart) {
  TempDir d;
  const std::string out = d.file("path.csv");
  // forest.yaml's tree rows put a trunk at (9, 15).
  const CliResult r = run_cli("path " + world("forest.yaml") + " --source pf_rrt --start 9,15,0 --out " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "infeasible_start");
  EXPECT_FALSE(std::filesystem::exists(out));
}
