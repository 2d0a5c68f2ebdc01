#pragma once
// An experiment file: worlds x tasks x global path sources x local planners x
// repetitions, read from strict YAML (an unknown key is an error). Every name is
// checked when the file is loaded (worlds and tasks exist, planners and global
// sources are known to their factories, every override is understood), so a bad
// file exits before a single episode runs.
//
//   name: table1
//   seed: 2024                 # experiment seed; every episode seed derives from it
//   repetitions: 5
//   variation:                 # what makes repetitions differ
//     start_xy_m: 0.10         # [m] start position jitter, uniform in +-value per axis
//     start_yaw_rad: 0.05      # [rad] start heading jitter, uniform in +-value
//     map_noise_m: 0.01        # [m] -> sim.map_noise_m (seeded per repetition)
//     imu_noise_rad: 0.002     # [rad] -> sim.imu_noise_rad
//   settings: {episode.timeout_s: 90}    # episode.*, sim.*, mpc.*, ground.* KEY: VALUE
//   worlds:
//     - {file: ../worlds/hilliness.yaml, tasks: [default]}   # tasks: default = the first
//   global_sources:
//     - {source: hybrid_astar}           # name defaults to source; set: {KEY: VALUE}
//     - {source: none}
//     - {plugin: plugins/libroute.so, set: {route.spacing_m: 0.5}}  # a global-path plugin
//                                        # (plugin.hpp), keys prefixed by its own name
//   planners:
//     - {planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}  # name defaults to planner
//     - {plugin: plugins/libmine.so, set: {mine.v_max: 0.5}}    # a planner plugin (plugin.hpp),
//                                        # keys prefixed by its own name; name defaults to it
//   snapshots:                 # optional: PNGs in each episode folder (see snapshots.hpp)
//     {at: [5, event], camera: chase, size: 1280x720, pies: 12}
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/snapshots.hpp"
#include "capbench/worlds/content_hash.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

using KeyValues = std::vector<std::pair<std::string, std::string>>;  // KEY=VALUE in file order

struct ExperimentVariation {
  double start_xy_m = 0.0;     // [m] half-width of the uniform start position jitter per axis
  double start_yaw_rad = 0.0;  // [rad] half-width of the uniform start heading jitter
  double map_noise_m = 0.0;    // [m] std dev of the mapped height noise (sim.map_noise_m)
  double imu_noise_rad = 0.0;  // [rad] std dev of the attitude noise (sim.imu_noise_rad)

  void fields(settings::Visitor& v);
};

struct ExperimentWorld {
  std::string file;                  // absolute path
  World world;
  RobotSpec robot;
  std::vector<std::string> tasks;    // names, resolved ("default" = the first task)
};

struct ExperimentGlobal {
  std::string name;    // unique within the experiment; used in episode ids and tables
  std::string source;  // hybrid_astar | pf_rrt | none | a global-path plugin's own name
  // A global-path plugin's shared object (absolute path) and file_content_hash; empty for
  // a built-in source. Given as `plugin: FILE` (relative to the experiment file) instead
  // of `source:`.
  std::string plugin, plugin_hash;
  KeyValues set;  // a built-in source's keys without prefix; a plugin's as <source>.KEY
};

struct ExperimentPlanner {
  std::string name;     // unique within the experiment
  std::string planner;  // factory name (cap, teb, ...; a plugin's own name)
  // A planner plugin's shared object (absolute path) and file_content_hash; empty for a
  // built-in planner. Given as `plugin: FILE` (relative to the experiment file) instead of
  // `planner:`.
  std::string plugin, plugin_hash;
  KeyValues set;        // the planner's own keys (<planner>.KEY)
  // The entry's mpc.* and episode.* keys, over the experiment's settings: configurations
  // that differ in the tracker or the episode limits are compared paired, as planners.
  KeyValues episode_set;
  EpisodeConfig episode;  // the experiment's episode config with episode_set applied
};

struct Experiment {
  std::string file;  // absolute path of the YAML
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  int repetitions = 1;
  ExperimentVariation variation;
  KeyValues settings;  // episode.* / sim.* / mpc.*
  EpisodeConfig episode;  // defaults + settings (seed and noise set per episode)
  std::vector<ExperimentWorld> worlds;
  std::vector<ExperimentGlobal> globals;
  std::vector<ExperimentPlanner> planners;
  // Pictures of every episode, rendered from its output folder after it finished;
  // not part of resolved() or hash(): they cannot change a result.
  SnapshotConfig snapshots;

  // Everything that can change an episode: the terrain by a hash of its exact heights,
  // the obstacles, every robot parameter, the episode, simulator and tracker settings,
  // the variation, each global source's overrides and each planner's resolved config
  // per world. Paths are not in it (the same experiment merges across checkouts), nor
  // the code revision (provenance, in run.json). Its hash identifies the experiment
  // for --resume and merge.
  nlohmann::ordered_json resolved() const;
  std::string hash() const;  // 16 hex digits of a 64-bit FNV-1a over resolved().dump()
};

// Loads and validates an experiment file; throws InputError(file, field, rule, line).
Experiment load_experiment(const std::string& path);

// fnv1a64 and hex16 (capbench/worlds/content_hash.hpp): for ids and hashes that must not
// change between platforms.

// FNV-1a over a heightfield's grid geometry and the bit patterns of its heights.
std::uint64_t terrain_content_hash(const Heightfield& h);

// 16 hex digits over the world's geometry: the terrain's content hash and every tree
// (position, radius, height). summary.json records it, so that a replay can tell
// whether a world file still holds the world the episode ran on. The ground's friction
// is not in it: settings may override it per run, and the record keeps it apart
// (config.ground), as the experiment hash does (worlds[].ground).
std::string world_content_hash(const World& w);

// 16 hex digits of FNV-1a over a file's bytes ("" when it cannot be read).
std::string file_content_hash(const std::string& path);

// The dotted path of the first place where two JSON values differ ("" when equal),
// e.g. "worlds[0].terrain.content_hash": what a refused merge or resume names.
std::string first_difference(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
                             const std::string& at = "");

}  // namespace capbench
