// Experiment files and their expansion into episodes: validation, ids, seeds, shards.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/sweep.hpp"
#include "capbench/worlds/error.hpp"
#include "sweep_fixtures.hpp"

namespace capbench {
namespace {

using testing::TempDir;
using testing::write_experiment;
using testing::write_flat_world;

// The InputError's field for a bad experiment file (empty if it loads).
std::string error_field(const std::string& path, std::string* rule = nullptr) {
  try {
    (void)load_experiment(path);
  } catch (const InputError& e) {
    if (rule) *rule = e.rule();
    return e.field();
  }
  return "";
}

TEST(Experiment, LoadsAndExpandsInFixedOrder) {
  TempDir d;
  write_flat_world(d);
  const Experiment e = load_experiment(write_experiment(d, "e.yaml", 3, "[{source: none}, {source: hybrid_astar}]"));
  EXPECT_EQ(e.name, "tiny");
  EXPECT_EQ(e.repetitions, 3);
  ASSERT_EQ(e.worlds.size(), 1u);
  EXPECT_EQ(e.worlds[0].tasks, std::vector<std::string>{"short"});
  EXPECT_DOUBLE_EQ(e.episode.timeout_s, 20.0);
  EXPECT_DOUBLE_EQ(e.episode.sim.map_noise_m, 0.002);
  const auto eps = expand_experiment(e);
  ASSERT_EQ(eps.size(), 6u);  // 1 world x 1 task x 2 globals x 3 repetitions x 1 planner
  EXPECT_EQ(eps[0].id, "flat__short__none__cap__r00");
  EXPECT_EQ(eps[5].id, "flat__short__hybrid_astar__cap__r02");
  std::set<std::string> ids;
  std::set<std::uint64_t> seeds;
  for (std::size_t k = 0; k < eps.size(); ++k) {
    EXPECT_EQ(eps[k].index, k);
    ids.insert(eps[k].id);
    seeds.insert(eps[k].seed);
  }
  EXPECT_EQ(ids.size(), eps.size());
  EXPECT_EQ(seeds.size(), eps.size());
}

TEST(Experiment, RepetitionJitterIsBoundedAndSharedAcrossSourcesAndPlanners) {
  TempDir d;
  write_flat_world(d);
  const Experiment e = load_experiment(write_experiment(
      d, "e.yaml", 4, "[{source: none}, {source: hybrid_astar}]",
      "[{planner: cap}, {planner: cap, name: cap_nocap, set: {cap.w_capsize: 0}}]"));
  const auto eps = expand_experiment(e);
  ASSERT_EQ(eps.size(), 16u);
  std::set<std::pair<double, double>> starts;
  for (const auto& s : eps) {
    EXPECT_LE(std::fabs(s.start.x - 2.0), 0.05 + 1e-12);
    EXPECT_LE(std::fabs(s.start.y - 3.0), 0.05 + 1e-12);
    EXPECT_LE(std::fabs(s.start.yaw), 0.05 + 1e-12);
    starts.insert({s.start.x, s.start.y});
    for (const auto& o : eps)
      if (o.repetition == s.repetition) {
        EXPECT_EQ(o.start.x, s.start.x);
        EXPECT_EQ(o.repetition_seed, s.repetition_seed);
      }
  }
  EXPECT_EQ(starts.size(), 4u);  // one start per repetition
}

TEST(Experiment, SeedsDependOnTheExperimentSeedAndIdOnly) {
  TempDir d;
  write_flat_world(d);
  const Experiment a = load_experiment(write_experiment(d, "a.yaml", 2));
  const Experiment b = load_experiment(write_experiment(d, "b.yaml", 5));  // more repetitions, same seed
  const auto ea = expand_experiment(a), eb = expand_experiment(b);
  for (const auto& s : ea) {
    bool found = false;
    for (const auto& t : eb)
      if (t.id == s.id) {
        found = true;
        EXPECT_EQ(t.seed, s.seed);
        EXPECT_EQ(t.start.x, s.start.x);
      }
    EXPECT_TRUE(found) << s.id;
  }
  EXPECT_EQ(a.hash(), load_experiment(d.file("a.yaml")).hash());
  EXPECT_NE(a.hash(), b.hash());
}

TEST(Experiment, ShardsPartitionTheEpisodes) {
  TempDir d;
  write_flat_world(d);
  const auto all = expand_experiment(load_experiment(write_experiment(d, "e.yaml", 7)));
  for (int n : {1, 2, 3, 10}) {
    std::multiset<std::string> got;
    for (int i = 0; i < n; ++i)
      for (const auto& s : select_shard(all, parse_shard(std::to_string(i) + "/" + std::to_string(n)))) got.insert(s.id);
    std::multiset<std::string> want;
    for (const auto& s : all) want.insert(s.id);
    EXPECT_EQ(got, want) << "N = " << n;
  }
  for (const char* bad : {"3/3", "-1/2", "1", "a/b", "0/0", "1/2x"})
    EXPECT_THROW(parse_shard(bad), InputError) << bad;
}

TEST(Experiment, BadFilesNameTheFieldAndRule) {
  TempDir d;
  write_flat_world(d);
  std::string rule;
  EXPECT_EQ(error_field(write_experiment(d, "p.yaml", 2, "[{source: none}]", "[{planner: nosuch}]"), &rule),
            "planners[0].planner");
  EXPECT_NE(rule.find("unknown local planner 'nosuch'"), std::string::npos) << rule;
  EXPECT_EQ(error_field(write_experiment(d, "w.yaml", 2, "[{source: none}]", "[{planner: cap}]", "missing.yaml")),
            "worlds[0].file");
  EXPECT_EQ(error_field(write_experiment(d, "z.yaml", 0), &rule), "repetitions");
  EXPECT_NE(rule.find(">= 1"), std::string::npos);
  EXPECT_EQ(error_field(write_experiment(d, "dp.yaml", 2, "[{source: none}]", "[{planner: cap}, {planner: cap}]"), &rule),
            "planners[1].name");
  EXPECT_NE(rule.find("duplicate"), std::string::npos);
  EXPECT_EQ(error_field(write_experiment(d, "dg.yaml", 2, "[{source: none}, {source: none}]")), "global_sources[1].name");
  EXPECT_EQ(error_field(write_experiment(d, "g.yaml", 2, "[{source: astar}]")), "global_sources[0].source");
  EXPECT_EQ(error_field(write_experiment(d, "k.yaml", 2, "[{source: none}]", "[{planner: cap, set: {cap.nokey: 1}}]")),
            "planners[0].set");
  EXPECT_EQ(error_field(write_experiment(d, "u.yaml", 2, "[{source: none}]", "[{planner: cap}]", "flat.yaml", "colour: red\n")),
            "colour");
  EXPECT_EQ(error_field(write_experiment(d, "t.yaml", 2, "[{source: none}]", "[{planner: cap}]", "flat.yaml",
                                         "")), "");
  // A task the world does not have, and a planner key in the episode settings.
  d.write("bt.yaml", "name: x\nrepetitions: 1\nworlds: [{file: flat.yaml, tasks: [nosuch]}]\n"
                     "global_sources: [{source: none}]\nplanners: [{planner: cap}]\n");
  EXPECT_EQ(error_field(d.file("bt.yaml")), "worlds[0].tasks");
  d.write("bs.yaml", "name: x\nrepetitions: 1\nsettings: {cap.v_max: 1}\nworlds: [{file: flat.yaml}]\n"
                     "global_sources: [{source: none}]\nplanners: [{planner: cap}]\n");
  EXPECT_EQ(error_field(d.file("bs.yaml")), "settings");
  d.write("bn.yaml", "name: 'a b'\nrepetitions: 1\nworlds: [{file: flat.yaml}]\n"
                     "global_sources: [{source: none}]\nplanners: [{planner: cap}]\n");
  EXPECT_EQ(error_field(d.file("bn.yaml")), "name");
}

TEST(Experiment, ShippedExperimentFilesAreValidOrNameTheMissingPlanner) {
  // table1.yaml and forest.yaml list TEB, Uneven and PUTN as well: until the
  // baselines are in the planner factory they must fail on exactly that field.
  for (const char* f : {"table1.yaml", "forest.yaml", "smoke.yaml"}) {
    const std::string path = testing::source_dir() + "/experiments/" + f;
    std::string rule;
    const std::string field = error_field(path, &rule);
    if (field.empty()) continue;
    EXPECT_NE(field.find("planners["), std::string::npos) << f << ": " << field << ": " << rule;
    EXPECT_NE(rule.find("unknown local planner"), std::string::npos) << f << ": " << rule;
  }
  const Experiment smoke = load_experiment(testing::source_dir() + "/experiments/smoke.yaml");
  EXPECT_GE(expand_experiment(smoke).size(), 2u);
}

}  // namespace
}  // namespace capbench
