#pragma once
// Table I from a run folder: the episodes' summary.json files grouped into cells
// (world, task, global source, planner); Upsilon and T as means over the successful
// repetitions, success rates with Wilson intervals, Upsilon over every episode, path
// length, percentile-bootstrap intervals of the means; the cells pooled over every
// (world, task) of the run; and paired tests between every two planners on the same
// (world, task, global source, repetition) (stats.hpp).
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "capbench/experiments/stats.hpp"

namespace capbench {

struct EpisodeRow {
  std::string id, world, task, global, global_source, planner, local_planner, status;
  int repetition = 0;
  bool success = false;
  std::optional<double> upsilon;  // [rad] over the episode up to its end, whatever its status
  std::optional<double> time_s;   // [s] time to goal (successful episodes)
  std::optional<double> path_m;   // [m] driven path length
  std::string split, difficulty;  // a suite episode's world split and task bin ("" otherwise)
};

// The summary.json of every finished episode under DIR/episodes, sorted by episode id;
// throws InputError for a folder without episodes or a summary that is not JSON.
struct EpisodeSummary {
  std::string file;
  nlohmann::json json;
};
std::vector<EpisodeSummary> load_episode_summaries(const std::string& dir);

// Every finished episode under DIR/episodes (sorted by id); throws InputError for a
// folder without episodes or an unreadable summary.
std::vector<EpisodeRow> load_episode_rows(const std::string& dir);

struct SampleStats {
  int n = 0;
  double mean = 0.0, std = 0.0;      // std: sample standard deviation (n - 1), 0 for n < 2
  double ci_lo = 0.0, ci_hi = 0.0;   // 95 % percentile bootstrap interval of the mean
};
// `seed` makes the bootstrap repeatable; `resamples` draws with replacement.
SampleStats sample_stats(const std::vector<double>& x, std::uint64_t seed, int resamples = 2000);

struct Cell {
  std::string world, task, global, global_source, planner, local_planner;
  int episodes = 0, successes = 0;
  SampleStats upsilon, time, path;  // over successful episodes only
  SampleStats upsilon_all;          // over every episode, each up to its end
  stats::Interval success_ci;       // Wilson 95 %
  std::map<std::string, int> statuses;  // status -> count
  double success_rate() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
};

// The name of the pooled scene: a cell or pair with world and task kPooled holds every
// (world, task) of the run.
inline const std::string kPooled = "(all)";
// The world of a group's cells and pairs: task is the split (train, test) or the
// difficulty bin (easy, medium, hard) of a suite run's episodes.
inline const std::string kBySplit = "(split)";
inline const std::string kByDifficulty = "(difficulty)";

// Cells pooled over the scenes of a group: (kPooled, kPooled) over all of them, then
// for a suite run one group per split and per difficulty bin present.
struct SceneGroup {
  std::string world, task;
  std::vector<std::pair<std::string, std::string>> members;  // (world, task)
};

// Planner A against planner B under one global source, over the repetitions both ran
// on each (world, task); `world` and `task` are kPooled for the pooled comparison. The
// Holm adjustment runs over the planner pairs of one (world, task, global), per test.
struct PairTest {
  std::string world, task, global, a, b;
  stats::McNemar success;
  double success_p_holm = 1.0;
  std::optional<int> pairs_needed;  // for 80 % power at 5 % (stats::mcnemar_pairs_needed)
  int both_reached = 0;
  stats::SignedRank upsilon, time;  // A - B over the pairs both reached
  double upsilon_p_holm = 1.0, time_p_holm = 1.0;
};

struct ResultTable {
  std::string experiment;
  std::vector<std::pair<std::string, std::string>> scenes;  // (world, task) in order
  std::vector<std::string> globals;   // column groups, in experiment order
  std::vector<std::string> planners;  // rows, in experiment order
  std::map<std::string, std::string> global_source, local_planner;  // name -> factory name
  std::map<std::tuple<std::string, std::string, std::string, std::string>, Cell> cells;  // (world, task, global, planner)
  // Present when the run has more than one (world, task): cells with world = task =
  // kPooled over all of them.
  bool pooled = false;
  std::vector<SceneGroup> groups;  // pooled first (when pooled), then by split and difficulty
  std::vector<PairTest> pairs;  // per scene, then per group, in table order
  std::vector<EpisodeRow> rows;  // the episodes the table was built from

  const Cell* cell(const std::string& world, const std::string& task, const std::string& global,
                   const std::string& planner) const;
};

// Groups rows into cells; the order of columns and rows follows DIR/run.json's
// experiment when there is one, else the names sorted.
ResultTable build_table(const std::vector<EpisodeRow>& rows, const std::string& dir = "");
ResultTable load_table(const std::string& dir);

enum class TableFormat { kMarkdown, kLatex, kCsv, kCsvPairs };
// md | latex | csv | csv-pairs; InputError otherwise.
TableFormat parse_table_format(const std::string& s);

// Table I (Upsilon and T, best in bold, "Fail" where no repetition succeeded), the
// statistics table (success with its Wilson interval, means +- std with bootstrap
// intervals, Upsilon over all episodes, path length) and the paired tests, per scene
// and pooled. With `paper`, the published numbers of the paper's Table I are printed
// beside ours. CSV: one row per cell (pooled cells included); csv-pairs: the paired
// tests (format_pairs_csv).
// Markdown and LaTeX print the per-scene tables only for runs of at most kMaxSceneTables
// scenes (a suite's 500 would bury the pooled ones); CSV always has every cell.
inline constexpr std::size_t kMaxSceneTables = 12;
std::string format_table(const ResultTable& t, TableFormat f, bool paper);
// The paired tests as CSV, one row per (scene, global, planner pair).
std::string format_pairs_csv(const ResultTable& t);

// Display names of Table I (a planner entry named other than its planner keeps its
// name, except Table I's CAP rows cap_paper and cap_no_capsize). The paper's numbers
// are printed beside the rows named as their planner and beside cap_paper.
std::string planner_label(const std::string& name, const std::string& factory_name);
std::string global_label(const std::string& name, const std::string& source);

// The paper's Table I: (Upsilon [rad], T [s]) per (local planner, global source);
// nullopt for "Fail"; no entry for a pair the paper does not have.
std::optional<std::optional<std::pair<double, double>>> paper_value(const std::string& local_planner,
                                                                     const std::string& global_source);

}  // namespace capbench
