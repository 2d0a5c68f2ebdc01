#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"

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
}

TEST(CliWorld, InfoOnForest) {
  const CliResult r = run_cli("world info " + source_dir() + "/worlds/forest.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GE(j["obstacles"].get<int>(), 30);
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
