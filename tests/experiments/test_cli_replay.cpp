// `capbench episode --replay SUMMARY`: an episode re-run from its record alone gives the
// same summary (apart from wall-clock timing and provenance) and the same series, byte
// for byte, for every local planner with every global source, and for an episode of
// `capbench run`.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../support/run_cli.hpp"

namespace capbench {
namespace {

using testing::read_file;
using testing::run_cli;
using testing::source_dir;
using testing::TempDir;

// What may differ between a run and its replay: wall-clock figures and where the
// files were.
nlohmann::json comparable(nlohmann::json j) {
  for (const char* k : {"timing", "git_revision", "world_file", "episode_id", "experiment", "experiment_hash", "repetition"})
    j.erase(k);
  j["config"]["robot"].erase("file");  // the hash of its bytes stays
  return j;
}

void expect_same_episode(const std::string& a, const std::string& b, const std::string& what) {
  const auto sa = nlohmann::json::parse(read_file(a + "/summary.json"));
  const auto sb = nlohmann::json::parse(read_file(b + "/summary.json"));
  const auto ca = comparable(sa), cb = comparable(sb);
  EXPECT_TRUE(ca == cb) << what << ": the replay's summary differs; first difference in:\n"
                        << nlohmann::json::diff(ca, cb).dump().substr(0, 400);
  for (const char* f : {"timeseries.csv", "trajectories.csv", "global_path.csv"}) {
    const bool there = std::filesystem::exists(a + "/" + f);
    EXPECT_EQ(there, std::filesystem::exists(b + "/" + f)) << what << ": " << f;
    if (there) {
      EXPECT_TRUE(read_file(a + "/" + f) == read_file(b + "/" + f)) << what << ": " << f << " differs";
    }
  }
}

TEST(CliReplay, EveryPlannerWithEveryGlobalSourceReplaysByteForByte) {
  const std::string world = source_dir() + "/experiments/worlds/smoke_hill.yaml";
  int drove = 0;
  for (const char* planner : {"cap", "teb", "putn", "uneven"})
    for (const char* global : {"none", "hybrid_astar", "pf_rrt"}) {
      const std::string what = std::string(planner) + "/" + global;
      TempDir d;
      // Settings away from their defaults, so that the replay must read them back.
      const std::string set = std::string(" --set episode.replan_hz=5 sim.map_noise_m=0.01 ground.mu_lateral=0.55 ") + planner +
                              (std::string(planner) == "cap" ? ".solver=ceres" : ".goal_margin=0.4");
      const auto r = run_cli("episode " + world + " --planner " + planner + " --global " + global +
                             " --seed 3 --timeout 2.5" + set + " --out " + d.file("a"));
      ASSERT_EQ(r.code, 0) << what << ": " << r.err;
      const auto replay = run_cli("episode --replay " + d.file("a/summary.json") + " --out " + d.file("b"));
      ASSERT_EQ(replay.code, 0) << what << ": " << replay.err;
      expect_same_episode(d.file("a"), d.file("b"), what);
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_EQ(j["config"]["ground"]["mu_lateral"], 0.55) << what;  // --set over the world's
      EXPECT_EQ(j["config"]["ground"]["mu_longitudinal"], 0.6) << what;  // the world's default
      if (j["metrics"]["replans"].is_number() && j["metrics"]["replans"].get<int>() > 0) ++drove;
    }
  EXPECT_GE(drove, 10);  // the replays compare episodes that drove, not empty records
}

TEST(CliReplay, AnEpisodeOfARunReplaysFromItsRecord) {
  TempDir d;
  const std::string exp = d.write("e.yaml",
                                  "name: replay\n"
                                  "seed: 3\n"
                                  "worlds: [{file: " + source_dir() + "/experiments/worlds/smoke_hill.yaml}]\n"
                                  "global_sources: [{source: pf_rrt}]\n"
                                  "planners: [{planner: teb, set: {teb.preset: scout}}]\n"
                                  "repetitions: 1\n"
                                  "variation: {start_xy_m: 0.2, start_yaw_rad: 0.1}\n"
                                  "settings: {episode.timeout_s: 2, ground.mu_longitudinal: 0.8}\n");
  const auto run = run_cli("run " + exp + " --out " + d.file("run") + " --no-table");
  ASSERT_EQ(run.code, 0) << run.err;
  std::string episode;
  for (const auto& e : std::filesystem::directory_iterator(d.file("run/episodes"))) episode = e.path().string();
  ASSERT_FALSE(episode.empty());
  EXPECT_EQ(nlohmann::json::parse(read_file(episode + "/summary.json"))["config"]["ground"]["mu_longitudinal"], 0.8);
  const auto replay = run_cli("episode --replay " + episode + "/summary.json --out " + d.file("b"));
  ASSERT_EQ(replay.code, 0) << replay.err;
  expect_same_episode(episode, d.file("b"), "run episode");
}

TEST(CliEpisode, GroundSettingsAreCheckedBeforeAnythingRuns) {
  TempDir d;
  const std::string world = source_dir() + "/experiments/worlds/smoke_hill.yaml";
  const auto high = run_cli("episode " + world + " --set ground.mu_lateral=5 --out " + d.file("a"));
  EXPECT_EQ(high.code, 2);
  EXPECT_NE(high.err.find("ground.mu_lateral"), std::string::npos) << high.err;
  const auto unknown = run_cli("episode " + world + " --set ground.mu=0.5 --out " + d.file("b"));
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("mu_longitudinal"), std::string::npos) << unknown.err;  // the known keys
  EXPECT_FALSE(std::filesystem::exists(d.file("a/summary.json")));
  EXPECT_FALSE(std::filesystem::exists(d.file("b/summary.json")));
}

TEST(CliReplay, ARecordThatCannotBeReplayedIsBadInput) {
  TempDir d;
  const std::string world = source_dir() + "/experiments/worlds/smoke_hill.yaml";
  const auto r = run_cli("episode " + world + " --timeout 0.3 --out " + d.file("a"));
  ASSERT_EQ(r.code, 0) << r.err;
  // Options that would change the episode are refused beside --replay.
  const auto extra = run_cli("episode --replay " + d.file("a/summary.json") + " --set cap.w_capsize=0 --out " + d.file("b"));
  EXPECT_EQ(extra.code, 2);
  EXPECT_NE(extra.err.find("--set"), std::string::npos) << extra.err;
  // A world file that holds another terrain.
  const std::string other = d.write("other.yaml",
                                    "name: smoke_hill\nrobot: " + source_dir() + "/worlds/robots/scout2.yaml\n"
                                    "terrain: {generator: plane, size: [12, 8], resolution: 0.1}\n"
                                    "tasks: [{name: flank, start: [2.0, 3.5, 0.0], goal: [9.0, 3.5]}]\n");
  const auto wrong = run_cli("episode " + other + " --replay " + d.file("a/summary.json") + " --out " + d.file("c"));
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("not the world the episode ran on"), std::string::npos) << wrong.err;
  // A record with a planner setting nobody declares.
  auto s = nlohmann::json::parse(read_file(d.file("a/summary.json")));
  s["config"]["planner"]["w_warp"] = 1;
  const std::string bad = d.write("bad.json", s.dump());
  const auto unknown = run_cli("episode " + world + " --replay " + bad + " --out " + d.file("e"));
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("cap.w_warp"), std::string::npos) << unknown.err;
  EXPECT_FALSE(std::filesystem::exists(d.file("b/summary.json")));
  EXPECT_FALSE(std::filesystem::exists(d.file("c/summary.json")));
}

}  // namespace
}  // namespace capbench
