#pragma once
// Runs the episodes of an experiment on a pool of threads and writes each as it
// finishes: DIR/episodes/<episode-id>/ is written under a temporary name and renamed
// when complete, so a folder with that name is a finished episode (the --resume
// rule), whatever killed the run before. DIR/run.json holds the resolved
// experiment, its hash and the provenance of every run that wrote into DIR.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/experiments/sweep.hpp"

namespace capbench {

// An exclusive lock (flock) on DIR/.capbench.lock, held while the object lives: a second
// `run` or `merge` writing into the same folder is refused with InputError("--out")
// instead of running every episode twice. The kernel drops the lock when the process
// ends, however it ends.
class OutputFolderLock {
 public:
  OutputFolderLock() = default;
  explicit OutputFolderLock(const std::string& dir);
  ~OutputFolderLock();
  OutputFolderLock(OutputFolderLock&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  OutputFolderLock& operator=(OutputFolderLock&& o) noexcept;
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Where a run writes, and nowhere else (every path is also checked to stay inside the
// output folder before it is written): each episode's folder, its temporary folder
// while it is written, and each world's maps.
std::filesystem::path episode_folder(const std::filesystem::path& out, const std::string& episode_id);
std::filesystem::path episode_temp_folder(const std::filesystem::path& out, const std::string& episode_id);
// `what` is one of "_slope.npy", "_height.npy", "_obstacles.npy", ".json".
std::filesystem::path world_map_file(const std::filesystem::path& out, const std::string& world_name,
                                     const std::string& what);

struct RunOptions {
  std::string out_dir;
  int jobs = 0;            // worker threads; 0 = one per hardware thread
  bool resume = false;     // skip finished episodes instead of refusing a used folder
  Shard shard;             // the slice of the episode list to run
  std::string command_line;  // recorded in run.json
  std::ostream* progress = nullptr;  // null: silent
  bool progress_tty = false;         // rewrite one line in place instead of printing lines
  // Last-resort wall-clock limit of one episode [s], against a planner that hangs: an
  // episode still running after it is written with status "timeout" (kWallTimeout) and
  // abandoned on its thread, and the sweep goes on. Episodes that end within it do not
  // depend on it. 0: max(1800 s, 60 x episode.timeout_s).
  double episode_wall_limit_s = 0.0;
  // Builds the local planner of a planner entry; empty: make_local_planner(). Lets an
  // embedding program (or a fault-injection test) run planners of its own.
  std::function<LocalPlannerInstance(const ExperimentPlanner&, const RobotSpec&)> make_planner;
};

struct RunReport {
  std::size_t total = 0;     // episodes in this shard
  std::size_t skipped = 0;   // already finished (resume)
  std::size_t ran = 0;
  std::size_t reached = 0;   // of those run
  std::size_t failed = 0;    // ran but did not reach the goal (any status)
  double wall_time_s = 0.0;
};

// Throws InputError for an unusable output folder (exit 2, before any episode runs)
// and RunError-like std::runtime_error when results cannot be written.
RunReport run_experiment(const Experiment& e, const RunOptions& opt);

// Statuses an episode row can have beyond EpisodeStatus: the episode job's
// (kGlobalPlanFailed, kInvalidStart, kEpisodeError in episode_job.hpp) and the runner's.
inline constexpr const char* kWallTimeout = "timeout";  // past RunOptions::episode_wall_limit_s

// The wall-clock limit [s] of an episode whose simulated timeout is timeout_s when none
// is given: max(1800 s, 60 x timeout_s), far beyond any episode that runs (the sweep's
// and `capbench episode`'s).
double default_episode_wall_limit_s(double timeout_s);
// The detail of a kWallTimeout episode.
std::string wall_limit_detail(double limit_s);

// Combines the outputs of shards (or partial runs) of one experiment into `out`.
// Throws InputError when a folder has no run.json or the experiment hashes differ.
struct MergeReport {
  std::size_t copied = 0, already_present = 0, expected = 0;
};
MergeReport merge_runs(const std::vector<std::string>& dirs, const std::string& out, const std::string& command_line);

// The episode ids that have a finished folder under DIR/episodes.
std::vector<std::string> finished_episodes(const std::string& dir);

}  // namespace capbench
