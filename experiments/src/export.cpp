#include "capbench/experiments/export.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/episode_job.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/table.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

// The metrics of summary.json, in its order, with the SQL type the OMPL log gives each.
const std::vector<std::pair<std::string, const char*>>& metric_columns() {
  static const std::vector<std::pair<std::string, const char*>> m{
      {"upsilon_rad", "REAL"},           {"max_abs_roll_rad", "REAL"},          {"max_abs_pitch_rad", "REAL"},
      {"time_to_goal_s", "REAL"},        {"episode_time_s", "REAL"},            {"path_length_m", "REAL"},
      {"final_distance_to_goal_m", "REAL"}, {"min_stability_margin_rad", "REAL"}, {"time_h_zero_s", "REAL"},
      {"stuck_detected_at_s", "REAL"},   {"replans", "INTEGER"},                {"plan_failures", "INTEGER"},
      {"plans_untraversable", "INTEGER"}};
  return m;
}

std::string str(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.contains(key) || !j[key].is_string()) throw InputError(file, key, "missing or not a string");
  return j[key].get<std::string>();
}

// "<world>__<task>__<global>": each part a checked name, as it becomes part of a file name.
std::string cell_of(const nlohmann::json& j, const std::string& file) {
  std::string cell;
  for (const char* part : {"world", "task", "global"}) {
    const std::string name = str(j, part, file);
    check_path_name(name, file, part);
    cell += (cell.empty() ? "" : "__") + name;
  }
  return cell;
}

// One planner of a cell: its episodes and its resolved settings.
struct PlannerRuns {
  std::string name;
  std::vector<std::pair<std::string, std::string>> settings;
  std::vector<const EpisodeSummary*> episodes;
};

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

const std::vector<std::string>& episode_status_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (auto s : {EpisodeStatus::kReached, EpisodeStatus::kTippedOver, EpisodeStatus::kCollision,
                   EpisodeStatus::kTerrainCollision, EpisodeStatus::kHighCentred, EpisodeStatus::kStuck, EpisodeStatus::kOutOfMap, EpisodeStatus::kTimeout,
                   EpisodeStatus::kPlannerFailure, EpisodeStatus::kNumericalFailure})
      n.push_back(to_string(s));
    for (const char* s : {kGlobalPlanFailed, kInvalidStart, kEpisodeError}) n.emplace_back(s);
    return n;
  }();
  return names;
}

std::vector<OmplLog> ompl_benchmark_logs(const std::string& dir) {
  const std::vector<EpisodeSummary> summaries = load_episode_summaries(dir);
  // The run's record, for what the log says about where and when it ran.
  nlohmann::json run;
  std::ifstream rf(fs::path(dir) / "run.json", std::ios::binary);
  if (rf) {
    try {
      run = nlohmann::json::parse(rf);
    } catch (const nlohmann::json::exception&) {
      throw InputError((fs::path(dir) / "run.json").string(), "", "is not valid JSON");
    }
  }
  const nlohmann::json first_run =
      run.contains("runs") && run["runs"].is_array() && !run["runs"].empty() ? run["runs"][0] : nlohmann::json::object();
  const auto run_text = [&](const char* key, const char* fallback) {
    return first_run.contains(key) && first_run[key].is_string() ? first_run[key].get<std::string>() : std::string(fallback);
  };
  const std::string experiment = run.value("experiment_name", fs::path(dir).filename().string());
  const auto& statuses = episode_status_names();

  std::vector<std::string> cells;
  std::map<std::string, std::vector<PlannerRuns>> by_cell;
  for (const EpisodeSummary& e : summaries) {
    const std::string cell = cell_of(e.json, e.file);
    if (!by_cell.count(cell)) cells.push_back(cell);
    auto& planners = by_cell[cell];
    const std::string planner = str(e.json, "planner", e.file);
    auto it = std::find_if(planners.begin(), planners.end(), [&](const PlannerRuns& p) { return p.name == planner; });
    if (it == planners.end()) {
      PlannerRuns p;
      p.name = planner;
      p.settings.emplace_back("local_planner", e.json.value("local_planner", planner));
      if (e.json.contains("config") && e.json["config"].contains("planner"))
        recorded_settings(e.json["config"]["planner"], "", p.settings);
      planners.push_back(std::move(p));
      it = planners.end() - 1;
    }
    it->episodes.push_back(&e);
  }

  std::vector<OmplLog> out;
  for (const std::string& cell : cells) {
    const auto& planners = by_cell[cell];
    const nlohmann::json& any = planners.front().episodes.front()->json;
    std::size_t runs = 0;
    double total = 0.0, timeout = 0.0;
    for (const auto& p : planners)
      for (const EpisodeSummary* e : p.episodes) {
        ++runs;
        const auto& m = e->json["metrics"];
        if (m.contains("episode_time_s") && m["episode_time_s"].is_number()) total += m["episode_time_s"].get<double>();
        if (e->json.contains("config") && e->json["config"].contains("episode"))
          timeout = e->json["config"]["episode"].value("timeout_s", timeout);
      }
    std::string t;
    const auto line = [&t](const std::string& s) { t += s + "\n"; };
    char buf[64];
    line("capbench version " + run_text("git_revision", "unknown"));
    line("Experiment " + experiment + "__" + cell);
    line("4 experiment properties");
    line("world VARCHAR(128) = " + str(any, "world", "summary"));
    line("task VARCHAR(128) = " + str(any, "task", "summary"));
    line("global VARCHAR(128) = " + str(any, "global", "summary"));
    line("global_source VARCHAR(128) = " +
         (any.contains("global_plan") ? any["global_plan"].value("source", std::string("none")) : std::string("none")));
    line("Running on " + run_text("host", "unknown"));
    line("Starting at " + run_text("date_utc", "unknown"));
    line("<<<|");
    line("capbench episodes of " + fs::path(dir).filename().string() + ", cell " + cell +
         ": the simulated time of an episode stands for OMPL's planning time");
    line("|>>>");
    line("<<<|");
    line(run_text("cpu", "unknown"));
    line("|>>>");
    line(std::to_string(any.value("seed", 0)) + " is the random seed");
    std::snprintf(buf, sizeof buf, "%.9g", timeout);
    line(std::string(buf) + " seconds per run");
    line("0 MB per run");
    line(std::to_string(planners.front().episodes.size()) + " runs per planner");
    std::snprintf(buf, sizeof buf, "%.9g", total);
    line(std::string(buf) + " seconds spent to collect the data");
    line("1 enum type");
    std::string e = "status";
    for (const auto& s : statuses) e += "|" + s;
    line(e);
    line(std::to_string(planners.size()) + " planners");
    for (const auto& p : planners) {
      line(p.name);
      line(std::to_string(p.settings.size()) + " common properties");
      for (const auto& [k, v] : p.settings) line(k + " = " + v);
      const auto& mcols = metric_columns();
      line(std::to_string(mcols.size() + 5) + " properties for each run");
      line("time REAL");  // OMPL's: here the simulated episode time [s]
      line("solved BOOLEAN");
      line("status ENUM");
      line("repetition INTEGER");
      line("seed INTEGER");
      for (const auto& [name, type] : mcols) line(name + " " + type);
      line(std::to_string(p.episodes.size()) + " runs");
      for (const EpisodeSummary* ep : p.episodes) {
        const nlohmann::json& j = ep->json;
        const auto& m = j["metrics"];
        const std::string status = str(j, "status", ep->file);
        const auto at = std::find(statuses.begin(), statuses.end(), status);
        if (at == statuses.end()) throw InputError(ep->file, "status", "'" + status + "' is not an episode status");
        std::string row = recorded_value_text(m.value("episode_time_s", nlohmann::json())) + "; ";
        row += std::string(j.value("success", false) ? "1" : "0") + "; ";
        row += std::to_string(at - statuses.begin()) + "; ";
        row += std::to_string(j.value("repetition", 0)) + "; ";
        row += std::to_string(j.value("seed", 0)) + "; ";
        for (const auto& [name, type] : mcols) row += recorded_value_text(m.value(name, nlohmann::json())) + "; ";
        line(row);
      }
      line(".");
    }
    out.push_back({cell, t});
  }
  return out;
}

std::string episodes_csv_long(const std::string& dir) {
  const std::vector<EpisodeSummary> summaries = load_episode_summaries(dir);
  // Every setting key of every episode, in the order first seen (episodes by id).
  std::vector<std::string> keys;
  std::set<std::string> seen;
  std::vector<std::map<std::string, std::string>> settings(summaries.size());
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    const nlohmann::json& j = summaries[i].json;
    std::vector<std::pair<std::string, std::string>> kv;
    if (j.contains("config")) recorded_settings(j["config"], "config.", kv);
    if (j.contains("global_plan") && j["global_plan"].contains("config"))
      recorded_settings(j["global_plan"]["config"], "global_plan.config.", kv);
    for (const auto& [k, v] : kv) {
      if (seen.insert(k).second) keys.push_back(k);
      settings[i][k] = v;
    }
  }
  const std::vector<std::string> head{"episode_id", "experiment", "world", "task", "global", "global_source",
                                      "planner", "local_planner", "repetition", "seed", "status", "success"};
  std::string out;
  const auto row = [&out](const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < cells.size(); ++k) out += (k ? "," : "") + csv_cell(cells[k]);
    out += "\n";
  };
  std::vector<std::string> header = head;
  for (const auto& [m, type] : metric_columns()) header.push_back(m);
  header.insert(header.end(), keys.begin(), keys.end());
  row(header);
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    const nlohmann::json& j = summaries[i].json;
    const std::string& f = summaries[i].file;
    std::vector<std::string> cells{j.value("episode_id", fs::path(f).parent_path().filename().string()),
                                   j.value("experiment", std::string()),
                                   str(j, "world", f),
                                   str(j, "task", f),
                                   str(j, "global", f),
                                   j.contains("global_plan") ? j["global_plan"].value("source", std::string()) : "",
                                   str(j, "planner", f),
                                   j.value("local_planner", std::string()),
                                   std::to_string(j.value("repetition", 0)),
                                   std::to_string(j.value("seed", 0)),
                                   str(j, "status", f),
                                   j.value("success", false) ? "true" : "false"};
    const auto& m = j.contains("metrics") ? j["metrics"] : nlohmann::json::object();
    for (const auto& [name, type] : metric_columns())
      cells.push_back(recorded_value_text(m.value(name, nlohmann::json())));
    for (const auto& k : keys) {
      const auto it = settings[i].find(k);
      cells.push_back(it == settings[i].end() ? "" : it->second);
    }
    row(cells);
  }
  return out;
}

}  // namespace capbench
