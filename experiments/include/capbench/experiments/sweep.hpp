#pragma once
// The episodes of an experiment, in a fixed order, with their ids and seeds.
// Nothing here depends on the order of execution, the number of threads or the
// shard: an episode's start jitter, global plan seed and sensor noise seed are
// functions of the experiment seed and the episode's own coordinates only.
#include <cstdint>
#include <string>
#include <vector>

#include "capbench/experiments/experiment.hpp"
#include "capbench/worlds/pose.hpp"

namespace capbench {

struct EpisodeSpec {
  std::size_t index = 0;        // position in the full, unsharded list
  std::string id;               // <world>__<task>__<global>__<planner>__r<k>: the folder name
  std::size_t world = 0;        // into Experiment::worlds
  std::string task;
  std::size_t global = 0;       // into Experiment::globals
  std::size_t planner = 0;      // into Experiment::planners
  int repetition = 0;           // 0-based
  // Shared by every planner and global source of one (world, task, repetition), so
  // that they start from the same jittered pose (common random numbers).
  std::uint64_t repetition_seed = 0;
  std::uint64_t global_seed = 0;  // seeds the global path source (plan shared by the planners)
  std::uint64_t seed = 0;         // this episode's sensor noise: mix(experiment seed, hash(id))
  Pose2 start;                    // the task's start plus the seeded jitter
};

// Every episode, ordered world, task, global source, repetition, planner.
std::vector<EpisodeSpec> expand_experiment(const Experiment& e);

struct Shard {
  int index = 0;  // 0-based
  int count = 1;
  bool contains(std::size_t episode_index) const {
    return static_cast<int>(episode_index % static_cast<std::size_t>(count)) == index;
  }
};
// "i/N" with 0 <= i < N; throws InputError("<cli>", "--shard", rule).
Shard parse_shard(const std::string& text);

std::vector<EpisodeSpec> select_shard(const std::vector<EpisodeSpec>& all, const Shard& shard);

// The key under which a global plan is shared: (world, task, source, repetition seed).
std::string global_plan_key(const Experiment& e, const EpisodeSpec& s);

}  // namespace capbench
