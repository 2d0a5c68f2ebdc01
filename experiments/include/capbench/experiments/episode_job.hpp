#pragma once
// One episode from its inputs to its record, the one path by which `capbench episode`,
// its replay and the experiment runner make an episode: the local planner is built,
// the start checked, the global path planned (or taken from a plan the caller shares
// between planners), the episode run and its summary made. Every failure on the way
// becomes the episode's status (the statuses of runner.hpp), never an exception.
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

// Statuses of the job's own, where no drive took place.
inline constexpr const char* kGlobalPlanFailed = "global_plan_failed";
inline constexpr const char* kInvalidStart = "invalid_start";
inline constexpr const char* kEpisodeError = "error";

// A global plan as the job uses it.
struct GlobalPlanOutcome {
  GlobalPlanResult result;
  // Set when result.status is ok; a path with no poses or a non-finite one is turned into
  // status numerical_failure, so that it never reaches the episode.
  std::shared_ptr<const GlobalPath> path;
  std::string error;                       // an exception of the source
  double wall_ms = 0.0;
  // The path's largest pitch and roll for the robot's contact rectangle on `prior`
  // (path_attitude); set with `path`.
  std::optional<PathAttitude> attitude;
};

// What makes a path that a source calls ok unusable ("" when nothing does): no poses, or
// a pose that is not finite. A source of the user's own (a plugin) may return any vector.
std::string global_path_defect(const GlobalPath& path);

// Plans with `source` (make_global_source's name, not "none") on `prior`, the whole world with its trees burnt in
// (World::mapped_heights), as every sweep does.
GlobalPlanOutcome plan_global_path(const std::string& source, const RobotSpec& robot, std::uint64_t seed,
                                   const ParamOverrides& set, const TerrainMap& prior, const Pose2& start,
                                   double goal_x, double goal_y);

struct EpisodeJob {
  const World* world = nullptr;
  const RobotSpec* robot = nullptr;
  EpisodeTask task;              // start and goal; the job adds the global path
  EpisodeConfig config;          // sim.seed included
  EpisodeProvenance provenance;  // world, files, planner and global names, seed, revision
  std::string local_planner = "cap";  // make_local_planner's name
  ParamOverrides planner_set;         // "cap.KEY" = VALUE
  // A planner plugin's file as summary.json records it (local_planner names the loaded
  // plugin); empty: its absolute path.
  std::string planner_plugin_file;
  std::string global_source = "none";  // make_global_source's name
  // A global-path plugin's file as summary.json records it (global_source names the
  // loaded plugin); empty: its absolute path.
  std::string global_plugin_file;
  ParamOverrides global_set;  // a built-in source's keys without prefix; a plugin's "<name>.KEY"
  std::uint64_t global_seed = 0;
  // Where the global plan comes from; empty: planned here on the world's prior map.
  std::function<GlobalPlanOutcome()> global_plan;
  // Builds the local planner instead of make_local_planner (tests).
  std::function<LocalPlannerInstance()> make_planner;
  // A status decided before the episode (status, detail): nothing runs.
  std::optional<std::pair<std::string, std::string>> forced;
};

struct EpisodeOutcome {
  EpisodeResult result;
  std::optional<std::string> own_status;  // a status of the job's, not of the drive
  std::shared_ptr<const GlobalPath> global_path;
  nlohmann::ordered_json summary;  // the record: summary.json

  bool success() const { return !own_status && result.success(); }
  std::string status() const { return own_status ? *own_status : to_string(result.status); }
};

EpisodeOutcome run_episode_job(const EpisodeJob& job);

// What an episode's summary.json says about how it was made: enough to run it again
// (`capbench episode --replay`). The robot, the episode, simulator and tracker
// settings, the planner's and the global source's resolved configs come from the
// record itself; only the terrain is read from the world file it names, and its content
// hash must match the record's.
struct EpisodeRecord {
  std::string world_file;  // the file the episode's world_file resolves to
  std::string world_hash;
  RobotSpec robot;
  std::string robot_file, robot_file_hash;  // as recorded (provenance only)
  EpisodeTask task;        // name, start, goal
  EpisodeConfig config;
  GroundContact ground;    // the world's ground as the episode ran on it
  std::string planner, local_planner;
  ParamOverrides planner_set;  // every recorded field, "<local_planner>.KEY" = VALUE
  std::string planner_plugin_file;  // as recorded; empty for a built-in planner (loaded when read)
  std::string global, global_source;
  std::string global_plugin_file;  // as recorded; empty for a built-in source (loaded when read)
  ParamOverrides global_set;  // every recorded field of the source's config (a plugin's prefixed)
  std::uint64_t global_seed = 0, seed = 0;
};

// Reads `summary_path`. A plugin's file (a planner's, a global path source's) is found as
// the world file is, loaded, and must have the recorded content hash. The world file: `world_file` when given, else the record's
// world_file, relative to the working directory or, for an episode of `capbench run`,
// to the folder of the experiment file that DIR/run.json names. Throws InputError
// naming the summary and the field for a record that cannot be replayed.
EpisodeRecord read_episode_record(const std::string& summary_path, const std::string& world_file = "");

// A file an episode's record names (its world_file, a plugin's file), found as a replay
// finds it: as given (absolute, or relative to the working directory), else relative to
// the folder of the experiment file that the run.json of the episode's run names (the
// summary being RUN/episodes/ID/summary.json), since `capbench run` records files
// relative to that. Throws InputError(summary_path, field, "... is not found from here"
// + hint).
std::string resolve_recorded_file(const std::string& recorded, const std::string& summary_path, const char* field,
                                  const char* hint);

// The job that re-runs a recorded episode on `world` (loaded from record.world_file,
// its `contact` set to record.ground).
EpisodeJob replay_job(const EpisodeRecord& record, const World& world);

// Writes an outcome's folder `dir` (created if needed): summary.json and, for an
// episode that drove, its series (write_episode_output); global_path.csv when a global
// path was planned. Throws std::runtime_error when a file cannot be written.
void write_episode_folder(const std::string& dir, const EpisodeOutcome& o);

}  // namespace capbench
