#include "capbench/experiments/episode_output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "capbench/worlds/error.hpp"
#include "text_util.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

using text::parse_double;
using text::split;
using text::trim;
constexpr double kTimeSlack = kLogTimeSlack;

// A CSV file with a header row, read by column name.
struct Csv {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> row_lines;  // 1-based file line of each row

  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(path, name, "column missing (expected the header episode_output.cpp writes)", 1);
    return static_cast<int>(it - header.begin());
  }
  double number(std::size_t row, int col) const {
    double v = 0.0;
    const auto& r = rows[row];
    if (static_cast<std::size_t>(col) >= r.size() || !parse_double(r[col], v))
      throw InputError(path, header[col], "'" + (static_cast<std::size_t>(col) < r.size() ? r[col] : "") +
                                              "' is not a finite number",
                       row_lines[row]);
    return v;
  }
};

Csv read_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path, "", "cannot be read (not an episode output folder?)");
  Csv c;
  c.path = path;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    line = trim(line);
    if (line.empty()) continue;
    if (c.header.empty()) {
      c.header = split(line, ',');
      continue;
    }
    c.rows.push_back(split(line, ','));
    c.row_lines.push_back(n);
  }
  if (c.header.empty()) throw InputError(path, "", "is empty (no header row)");
  return c;
}

nlohmann::json read_summary(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "", "cannot be read (not an episode output folder?)");
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, "", "is not valid JSON");
  }
}

// Fixed formatting: the same doubles always give the same bytes.
void put(std::string& out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", v);
  out.append(buf, static_cast<std::size_t>(n));
}

nlohmann::ordered_json opt(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json latency_json(const std::vector<double>& ms) {
  const LatencyStats s = latency_stats(ms);
  return {{"count", s.count}, {"mean_ms", s.mean}, {"p95_ms", s.p95}, {"max_ms", s.max}};
}

}  // namespace

nlohmann::ordered_json suite_record(const World& world, const std::string& task) {
  if (!world.suite) return nullptr;
  nlohmann::ordered_json j;
  j["name"] = world.suite->suite;
  j["family"] = world.suite->family;
  j["split"] = world.suite->split;
  j["index"] = world.suite->index;
  for (const Task& t : world.tasks)
    if (t.name == task && t.difficulty) {
      const TaskDifficulty& d = *t.difficulty;
      j["difficulty"] = {{"bin", d.bin},
                         {"straight_max_slope_deg", d.straight_max_slope_deg},
                         {"detour_ratio", d.detour_ratio},
                         {"route_length_m", d.route_length_m},
                         {"obstacle_density", d.obstacle_density}};
    }
  return j;
}

nlohmann::ordered_json to_json(const EpisodeConfig& c) { return settings::to_json(settings::of(c)); }

// The settings, and the URDF's inertia tensor where the robot has one (not a setting:
// a robot without one records exactly its settings, as before there was one).
nlohmann::ordered_json to_json(const RobotSpec& r) {
  nlohmann::ordered_json j = settings::to_json(settings::of(r));
  if (!r.inertia.empty()) j["inertia"] = r.inertia;  // [kg m^2] ixx, iyy, izz, ixy, ixz, iyz about the centre of mass
  return j;
}

nlohmann::ordered_json episode_summary(const EpisodeResult& r, const EpisodeTask& task, const EpisodeConfig& cfg,
                                       const GroundContact& ground, const RobotSpec& robot,
                                       const EpisodeProvenance& p) {
  nlohmann::ordered_json j;
  j["status"] = to_string(r.status);
  j["success"] = r.success();
  j["detail"] = r.detail;
  j["world"] = p.world_name;
  j["world_file"] = p.world_file;
  j["world_hash"] = p.world_hash;
  j["task"] = task.name;
  j["start"] = {task.start.x, task.start.y, task.start.yaw};
  j["goal"] = task.goal_yaw ? nlohmann::ordered_json{task.goal_x, task.goal_y, *task.goal_yaw}
                            : nlohmann::ordered_json{task.goal_x, task.goal_y};
  j["planner"] = p.planner;
  j["global"] = p.global;
  j["seed"] = p.seed;
  j["git_revision"] = p.git_revision;
  if (!p.suite.is_null()) j["suite"] = p.suite;

  nlohmann::ordered_json m;
  m["upsilon_rad"] = r.upsilon;
  m["max_abs_roll_rad"] = r.max_abs_roll;
  m["max_abs_pitch_rad"] = r.max_abs_pitch;
  m["time_to_goal_s"] = opt(r.time_to_goal);
  m["episode_time_s"] = r.end_time;
  m["path_length_m"] = r.path_length;
  m["final_distance_to_goal_m"] = r.final_distance_to_goal;
  m["min_stability_margin_rad"] = r.min_stability_margin;
  m["time_h_zero_s"] = r.time_h_zero;
  m["stuck_detected_at_s"] = opt(r.stuck_at);
  m["replans"] = r.replans.size();
  m["plan_failures"] = r.plan_failures;
  m["plans_untraversable"] = r.plans_untraversable;
  j["metrics"] = m;

  nlohmann::ordered_json c = to_json(cfg);
  c["ground"] = settings::to_json(settings::of(ground));
  nlohmann::ordered_json rj = {{"file", p.robot_file}, {"file_hash", p.robot_file_hash}};
  // The URDF the robot file names, as it names it (relative to the robot file), and the
  // hash of the bytes read: provenance, as the robot file's own.
  if (!robot.source.urdf_given.empty()) {
    rj["urdf"] = robot.source.urdf_given;
    rj["urdf_hash"] = robot.source.urdf_hash;
  }
  rj.update(to_json(robot));
  c["robot"] = rj;
  c["planner"] = p.planner_config;
  j["config"] = c;

  // Wall-clock figures only below: they differ between runs and machines.
  nlohmann::ordered_json t;
  t["planning_latency"] = latency_json(r.plan_latency_ms);
  t["mpc_latency"] = latency_json(r.mpc_latency_ms);
  t["wall_time_s"] = r.wall_time_s;
  t["realtime_factor"] = r.wall_time_s > 0 ? r.end_time / r.wall_time_s : 0.0;
  j["timing"] = t;
  return j;
}

std::string timeseries_csv(const EpisodeResult& r) {
  std::string out = "t,x,y,z,roll,pitch,yaw,v,omega,cmd_v,cmd_omega,stability_margin,H\n";
  out.reserve(out.size() + r.series.size() / std::max(1, r.log_every) * 140);
  const auto row = [&](const EpisodeSample& s) {
    const double vals[] = {s.t,     s.x,     s.y,     s.z,         s.roll,          s.pitch,          s.yaw,
                           s.v,     s.omega, s.cmd_v, s.cmd_omega, s.stability_margin, s.H};
    for (std::size_t k = 0; k < std::size(vals); ++k) {
      if (k) out += ',';
      put(out, vals[k]);
    }
    out += '\n';
  };
  const std::size_t every = static_cast<std::size_t>(std::max(1, r.log_every));
  for (std::size_t k = 0; k < r.series.size(); k += every) row(r.series[k]);
  // The final state always appears, so the file shows how the episode ended.
  if (!r.series.empty() && (r.series.size() - 1) % every != 0) row(r.series.back());
  return out;
}

std::string latencies_csv(const EpisodeResult& r) {
  std::string out = "replan,t,planning_ms\n";
  for (std::size_t k = 0; k < r.plan_latency_ms.size(); ++k) {
    out += std::to_string(k);
    out += ',';
    put(out, k < r.replans.size() ? r.replans[k].t : r.end_time);
    out += ',';
    put(out, r.plan_latency_ms[k]);
    out += '\n';
  }
  return out;
}

std::string trajectories_csv(const EpisodeResult& r) {
  std::string out = "replan,t_plan,status,k,t,x,y,yaw\n";
  for (const ReplanRecord& rec : r.replans) {
    double t = 0.0;
    for (std::size_t k = 0; k < rec.trajectory.poses.size(); ++k) {
      const Pose2& p = rec.trajectory.poses[k];
      out += std::to_string(rec.index);
      out += ',';
      put(out, rec.t);
      out += ',';
      out += to_string(rec.status);
      out += ',';
      out += std::to_string(k);
      out += ',';
      put(out, t);
      for (double v : {p.x, p.y, p.yaw}) {
        out += ',';
        put(out, v);
      }
      out += '\n';
      if (k < rec.trajectory.dt.size()) t += rec.trajectory.dt[k];
    }
    // A failed plan keeps a row of its own so that failures are visible in order.
    if (rec.trajectory.poses.empty()) {
      out += std::to_string(rec.index) + ",";
      put(out, rec.t);
      out += "," + to_string(rec.status) + ",,,,,\n";
    }
  }
  return out;
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw std::runtime_error("cannot write " + path);
    f << text;
    f.flush();
    if (!f) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + path + " (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + ec.message());
  }
}

void write_episode_output(const std::string& dir, const EpisodeResult& r, const nlohmann::ordered_json& summary) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error("cannot create output directory " + dir);
  const fs::path d(dir);
  // The summary last: its presence marks a complete output directory.
  write_text_atomic((d / "timeseries.csv").string(), timeseries_csv(r));
  write_text_atomic((d / "latencies.csv").string(), latencies_csv(r));
  write_text_atomic((d / "trajectories.csv").string(), trajectories_csv(r));
  write_text_atomic((d / "summary.json").string(), summary.dump(2) + "\n");
}

// ---- reading a folder back ----

std::string recorded_value_text(const nlohmann::json& v) {
  if (v.is_null()) return "";
  return v.is_string() ? v.get<std::string>() : v.dump();
}

void recorded_settings(const nlohmann::json& config, const std::string& prefix,
                       std::vector<std::pair<std::string, std::string>>& out) {
  for (const auto& [k, v] : config.items()) {
    if (v.is_object()) recorded_settings(v, prefix + k + ".", out);
    else out.emplace_back(prefix + k, recorded_value_text(v));
  }
}

std::optional<double> EpisodeLog::event_time() const {
  if (status == "reached") return time_to_goal ? *time_to_goal : end_time;
  for (const char* s : {"tipped_over", "collision", "terrain_collision", "high_centred", "stuck", "out_of_map",
                        "planner_failure", "numerical_failure"})
    if (status == s) return end_time;
  return std::nullopt;
}

const LoggedPose& EpisodeLog::pose_at(double t) const {
  // Invariant: callers resolve t within [front.t, back.t] first (resolve_snapshot_time).
  const auto it = std::upper_bound(samples.begin(), samples.end(), t + kTimeSlack,
                                   [](double v, const LoggedPose& p) { return v < p.t; });
  return it == samples.begin() ? samples.front() : *(it - 1);
}

const LoggedPlan* EpisodeLog::plan_at(double t) const {
  const LoggedPlan* best = nullptr;
  for (const LoggedPlan& p : plans)
    if (p.t_plan <= t + kTimeSlack) best = &p;
  return best;
}

EpisodeLog read_episode_log(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, "--episode", "is not a directory");
  EpisodeLog log;
  log.dir = dir;
  const std::string summary_path = (fs::path(dir) / "summary.json").string();
  const nlohmann::json s = read_summary(summary_path);
  auto text = [&](const char* key) {
    if (!s.contains(key) || !s[key].is_string()) throw InputError(summary_path, key, "missing or not a string");
    return s[key].get<std::string>();
  };
  log.status = text("status");
  log.world = text("world");
  log.planner = text("planner");
  if (!s.contains("metrics") || !s["metrics"].is_object())
    throw InputError(summary_path, "metrics", "missing or not an object");
  const nlohmann::json& m = s["metrics"];
  if (!m.contains("episode_time_s") || !m["episode_time_s"].is_number())
    throw InputError(summary_path, "metrics.episode_time_s",
                     "missing or null (status '" + log.status + "': the episode did not drive)");
  log.end_time = m["episode_time_s"].get<double>();
  if (m.contains("time_to_goal_s") && m["time_to_goal_s"].is_number())
    log.time_to_goal = m["time_to_goal_s"].get<double>();

  const Csv ts = read_csv((fs::path(dir) / "timeseries.csv").string());
  const int ct = ts.column("t"), cx = ts.column("x"), cy = ts.column("y"), cz = ts.column("z");
  const int cr = ts.column("roll"), cp = ts.column("pitch"), cyaw = ts.column("yaw");
  for (std::size_t k = 0; k < ts.rows.size(); ++k) {
    LoggedPose p;
    p.t = ts.number(k, ct);
    p.x = ts.number(k, cx);
    p.y = ts.number(k, cy);
    p.z = ts.number(k, cz);
    p.roll = ts.number(k, cr);
    p.pitch = ts.number(k, cp);
    p.yaw = ts.number(k, cyaw);
    if (!log.samples.empty() && p.t < log.samples.back().t)
      throw InputError(ts.path, "t", "goes backwards in time", ts.row_lines[k]);
    log.samples.push_back(p);
  }
  if (log.samples.empty()) throw InputError(ts.path, "", "has no samples");

  const Csv tr = read_csv((fs::path(dir) / "trajectories.csv").string());
  const int rr = tr.column("replan"), rt = tr.column("t_plan"), rs = tr.column("status");
  const int rx = tr.column("x"), ry = tr.column("y"), ryaw = tr.column("yaw");
  for (std::size_t k = 0; k < tr.rows.size(); ++k) {
    const auto& row = tr.rows[k];
    if (static_cast<std::size_t>(rs) >= row.size() || row[rs] != "ok") continue;  // a failed plan: no poses
    const int replan = static_cast<int>(tr.number(k, rr));
    if (log.plans.empty() || log.plans.back().replan != replan) {
      LoggedPlan p;
      p.replan = replan;
      p.t_plan = tr.number(k, rt);
      log.plans.push_back(p);
    }
    log.plans.back().poses.push_back({tr.number(k, rx), tr.number(k, ry), tr.number(k, ryaw)});
  }
  return log;
}

}  // namespace capbench
