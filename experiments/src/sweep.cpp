#include "capbench/experiments/sweep.hpp"

#include <cassert>
#include <cstdio>
#include <set>

#include "capbench/worlds/error.hpp"
#include "capbench/worlds/rng.hpp"

namespace capbench {

std::vector<EpisodeSpec> expand_experiment(const Experiment& e) {
  std::vector<EpisodeSpec> out;
  std::set<std::string> ids;
  for (std::size_t w = 0; w < e.worlds.size(); ++w) {
    const ExperimentWorld& ew = e.worlds[w];
    for (const std::string& task_name : ew.tasks) {
      const Task& task = ew.world.task(task_name);
      for (std::size_t g = 0; g < e.globals.size(); ++g) {
        for (int k = 0; k < e.repetitions; ++k) {
          const std::string rep_key = ew.world.name + "/" + task_name + "/" + std::to_string(k);
          const std::uint64_t rep_seed = Rng::mix(e.seed, fnv1a64(rep_key));
          // The jitter stream comes from the repetition alone, so every planner
          // and every global source sees the same start in repetition k.
          Rng jitter(rep_seed);
          Pose2 start = task.start;
          start.x += jitter.uniform(-e.variation.start_xy_m, e.variation.start_xy_m);
          start.y += jitter.uniform(-e.variation.start_xy_m, e.variation.start_xy_m);
          start.yaw += jitter.uniform(-e.variation.start_yaw_rad, e.variation.start_yaw_rad);
          for (std::size_t p = 0; p < e.planners.size(); ++p) {
            EpisodeSpec s;
            s.index = out.size();
            char rep[16];
            std::snprintf(rep, sizeof rep, "r%02d", k);
            s.id = ew.world.name + "__" + task_name + "__" + e.globals[g].name + "__" + e.planners[p].name + "__" + rep;
            s.world = w;
            s.task = task_name;
            s.global = g;
            s.planner = p;
            s.repetition = k;
            s.repetition_seed = rep_seed;
            s.global_seed = Rng::mix(rep_seed, fnv1a64(e.globals[g].source));
            s.seed = Rng::mix(e.seed, fnv1a64(s.id));
            s.start = start;
            if (!ids.insert(s.id).second)
              throw InputError(e.file, "planners", "episode id '" + s.id + "' is ambiguous: rename a world, task, source or planner");
            out.push_back(std::move(s));
          }
        }
      }
    }
  }
  return out;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t p1 = 0, p2 = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    s.index = std::stoi(a, &p1);
    s.count = std::stoi(b, &p2);
    if (p1 != a.size() || p2 != b.size()) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw InputError("<cli>", "--shard", "'" + text + "': expected i/N, e.g. 0/4");
  }
  if (s.count < 1) throw InputError("<cli>", "--shard", "'" + text + "': N must be >= 1");
  if (s.index < 0 || s.index >= s.count) throw InputError("<cli>", "--shard", "'" + text + "': i must be in [0, N)");
  return s;
}

std::vector<EpisodeSpec> select_shard(const std::vector<EpisodeSpec>& all, const Shard& shard) {
  std::vector<EpisodeSpec> out;
  for (const auto& s : all)
    if (shard.contains(s.index)) out.push_back(s);
  return out;
}

std::string global_plan_key(const Experiment& e, const EpisodeSpec& s) {
  return e.worlds[s.world].world.name + "/" + s.task + "/" + e.globals[s.global].name + "/" +
         std::to_string(s.repetition_seed);
}

}  // namespace capbench
