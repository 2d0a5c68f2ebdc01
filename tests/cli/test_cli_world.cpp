#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_cli.hpp"
#include "capbench/version.hpp"

using namespace capbench::testing;

TEST(CliWorld, InfoOnHilliness) {
  const CliResult r = run_cli("world info " + source_dir() + "/worlds/hilliness.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["size_m"][0].get<double>(), 40.0, 1e-9);
  EXPECT_NEAR(j["resolution_m"].get<double>(), 0.1, 1e-12);
  EXPECT_EQ(j["bounds"].size(), 4u);
  EXPECT_GT(j["slope_deg"]["max"].get<double>(), 40.0);
  EXPECT_LE(j["slope_deg"]["p50"].get<double>(), j["slope_deg"]["p95"].get<double>());
  EXPECT_GE(j["tasks"].size(), 3u);
  EXPECT_EQ(j["tasks"][0]["name"], "default");
  EXPECT_TRUE(j.contains("z_min") && j.contains("z_max") && j.contains("obstacles"));
  // The default task's straight line crosses the face steeper than 40 deg, but the
  // route check finds the ramp round the hill: a detour of more than half again.
  const auto& rc = j["tasks"][0]["route_check"];
  EXPECT_TRUE(rc["found"].get<bool>());
  EXPECT_GT(rc["straight_max_slope_deg"].get<double>(), 40.0);
  EXPECT_GT(rc["detour_ratio"].get<double>(), 1.5);
  EXPECT_EQ(j["obstacle_density"].get<double>(), 0.0);
}

TEST(CliWorld, InfoOnForest) {
  const CliResult r = run_cli("world info " + source_dir() + "/worlds/forest.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["obstacles"].get<int>(), 30);
  EXPECT_GT(j["obstacle_density"].get<double>(), 0.0);  // trees burnt in, as the global planners see them
  EXPECT_TRUE(j["tasks"][0]["route_check"]["found"].get<bool>());
}

TEST(CliWorld, UsageAndBadInputExitTwoWithOneLine) {
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("nonsense").code, 2);
  EXPECT_EQ(run_cli("--help").code, 0);
  const CliResult m = run_cli("world info /no/such/world.yaml");
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(count_lines(m.err), 1) << m.err;
  EXPECT_NE(m.err.find("/no/such/world.yaml"), std::string::npos);
  EXPECT_TRUE(m.out.empty());
}

// --version says the project's version (CMakeLists.txt's project(... VERSION), through
// the generated version.hpp) and the planner plugin ABI a plugin must be built for.
TEST(CliWorld, VersionIsTheProjectVersionAndThePluginAbi) {
  std::ifstream f(source_dir() + "/CMakeLists.txt");
  std::stringstream text;
  text << f.rdbuf();
  // No std::regex: GCC 12 warns inside <regex> at -O1 (the sanitizer build's -Werror).
  const std::string cmake = text.str(), key = "project(capbench VERSION ";
  const std::size_t at = cmake.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::size_t begin = at + key.size(), end = cmake.find_first_not_of("0123456789.", begin);
  const std::string version = cmake.substr(begin, end - begin);
  EXPECT_EQ(version, CAPBENCH_VERSION_STRING);
  const CliResult r = run_cli("--version");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "capbench " + version + " (planner plugin ABI " + std::to_string(CAPBENCH_PLANNER_PLUGIN_ABI) + ")\n");
}
