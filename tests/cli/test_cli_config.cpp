// `capbench config list`: generated from the declarations, it is what the README's
// settings tables say (regenerate them with the command below when this fails), and
// every declared episode, simulator, tracker, robot, planner and global-source field is
// in an episode's summary.json, so a result records each setting it ran with.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "../support/run_cli.hpp"

using namespace capbench::testing;

namespace {

const char* kBegin = "<!-- capbench config list --format md: begin -->\n";
const char* kEnd = "<!-- capbench config list --format md: end -->";

// The dotted leaf keys of a JSON object.
void leaves(const nlohmann::json& j, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& [k, v] : j.items()) {
    if (v.is_object()) leaves(v, prefix + k + ".", out);
    else out.insert(prefix + k);
  }
}

}  // namespace

TEST(ConfigList, TheReadmeTablesAreTheGeneratedOnes) {
  const CliResult r = run_cli("config list --format md");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string readme = read_file(source_dir() + "/README.md");
  const auto b = readme.find(kBegin), e = readme.find(kEnd);
  ASSERT_NE(b, std::string::npos) << "README.md has no generated settings block";
  ASSERT_NE(e, std::string::npos);
  const std::string block = readme.substr(b + std::string(kBegin).size(), e - b - std::string(kBegin).size());
  std::size_t at = 0;
  while (at < block.size() && at < r.out.size() && block[at] == r.out[at]) ++at;
  const std::size_t line_start = block.rfind('\n', at == 0 ? 0 : at - 1);
  EXPECT_TRUE(block == r.out) << "README.md's settings tables differ from `capbench config list --format md` from: "
                          << block.substr(line_start == std::string::npos ? 0 : line_start + 1, 120)
                          << "\npaste the command's output between the markers";
}

TEST(ConfigList, JsonListsEachFieldOnceWithItsDeclaration) {
  const CliResult r = run_cli("config list --format json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::set<std::string> seen;
  for (const auto& row : j) {
    const std::string id = row["group"].get<std::string>() + ":" + row["key"].get<std::string>();
    EXPECT_TRUE(seen.insert(id).second) << id;
    EXPECT_FALSE(row["description"].get<std::string>().empty()) << id;
    for (const char* k : {"type", "unit", "default", "range"}) EXPECT_TRUE(row.contains(k)) << id;
  }
  EXPECT_TRUE(seen.count("sim:sim.physics_hz"));
  EXPECT_TRUE(seen.count("robot:sim.track_factor"));
  EXPECT_TRUE(seen.count("ground:ground.mu_longitudinal"));
  EXPECT_FALSE(seen.count("robot:sim.friction"));  // friction is the ground's
  const CliResult bad = run_cli("config list warp");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("known: episode, sim, mpc, ground, variation, robot, cap, teb, putn, uneven, hybrid_astar, pf_rrt"),
            std::string::npos)
      << bad.err;
}

// For each planner and global source, every key `config list` declares for them is in
// the summary of an episode that used them, where the record keeps it.
TEST(ConfigList, AnEpisodeSummaryRecordsEveryDeclaredField) {
  const auto list = nlohmann::json::parse(run_cli("config list --format json").out);
  const std::vector<std::pair<std::string, std::string>> runs{
      {"cap", "hybrid_astar"}, {"teb", "pf_rrt"}, {"putn", "none"}, {"uneven", "none"}};
  for (const auto& [planner, global] : runs) {
    TempDir d;
    const CliResult ep = run_cli("episode " + source_dir() + "/experiments/worlds/smoke_hill.yaml --timeout 0.3 --planner " +
                                 planner + " --global " + global + " --out " + d.file("ep"));
    ASSERT_EQ(ep.code, 0) << ep.err;
    const auto summary = nlohmann::json::parse(read_file(d.file("ep/summary.json")));
    std::set<std::string> recorded;
    leaves(summary, "", recorded);
    std::size_t checked = 0;
    for (const auto& row : list) {
      const std::string group = row["group"], key = row["key"];
      std::string at;
      if (group == "episode" || group == "sim" || group == "mpc") at = "config." + key;
      else if (group == "robot") at = "config.robot." + key;
      else if (group == planner) at = "config.planner." + key.substr(planner.size() + 1);
      else if (group == global) at = "global_plan.config." + key;
      else continue;  // an experiment's variation, or a planner or source this episode did not use
      EXPECT_TRUE(recorded.count(at)) << at << " is declared but not in " << planner << "/" << global << "'s summary.json";
      ++checked;
    }
    EXPECT_GE(checked, 80u) << planner << "/" << global;
  }
}
