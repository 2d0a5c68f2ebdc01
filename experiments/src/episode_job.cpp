#include "capbench/experiments/episode_job.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "capbench/experiments/experiment.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

namespace fs = std::filesystem;

std::string global_path_defect(const GlobalPath& path) {
  if (path.poses.empty()) return "the source returned status ok with no poses";
  for (std::size_t k = 0; k < path.poses.size(); ++k) {
    const Pose2& q = path.poses[k];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.yaw))
      return "the source returned status ok with a non-finite pose (index " + std::to_string(k) + ")";
  }
  return "";
}

GlobalPlanOutcome plan_global_path(const std::string& source, const RobotSpec& robot, std::uint64_t seed,
                                   const ParamOverrides& set, const TerrainMap& prior, const Pose2& start,
                                   double goal_x, double goal_y) {
  GlobalPlanOutcome g;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    auto planner = make_global_source(source, robot, seed, set);
    g.result = planner->plan(prior, start, goal_x, goal_y);
    if (g.result.status == PlanStatus::kOk) {
      if (std::string defect = global_path_defect(g.result.path); !defect.empty()) {
        g.result.status = PlanStatus::kNumericalFailure;
        g.result.message = defect + (g.result.message.empty() ? "" : " (its message: " + g.result.message + ")");
      }
    }
    if (g.result.status == PlanStatus::kOk) {
      g.path = std::make_shared<const GlobalPath>(g.result.path);
      g.attitude = path_attitude(prior, *g.path, robot);
    }
  } catch (const std::exception& ex) {
    g.error = ex.what();
  }
  g.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return g;
}

EpisodeOutcome run_episode_job(const EpisodeJob& job) {
  const World& world = *job.world;
  const RobotSpec& robot = *job.robot;
  EpisodeOutcome o;
  EpisodeTask task = job.task;
  EpisodeProvenance p = job.provenance;
  std::string detail;

  nlohmann::ordered_json global_json;
  global_json["source"] = job.global_source;
  global_json["seed"] = job.global_seed;
  double global_ms = 0.0;

  LocalPlannerInstance planner;
  if (job.forced) {
    o.own_status = job.forced->first;
    detail = job.forced->second;
  } else {
    try {
      global_json["config"] = resolved_global_config(job.global_source, robot, job.global_set);
      planner = job.make_planner ? job.make_planner() : make_local_planner(job.local_planner, robot, job.planner_set);
      p.planner_config = planner.config;
    } catch (const std::exception& ex) {
      o.own_status = kEpisodeError;
      detail = std::string("planner construction: ") + ex.what();
      // A plugin's settings were checked before (local_planner_config): recorded still.
      if (find_plugin(PluginKind::kPlanner, job.local_planner)) {
        try {
          p.planner_config = local_planner_config(job.local_planner, robot, job.planner_set);
        } catch (const std::exception&) {
        }
      }
    }
  }
  if (!o.own_status) {
    try {
      world.check_position(task.start.x, task.start.y, 0.0, "start");
    } catch (const InputError& ex) {
      o.own_status = kInvalidStart;
      detail = std::string("start: ") + ex.what();
    }
  }
  if (!o.own_status && job.global_source != "none") {
    GlobalPlanOutcome plan;
    if (job.global_plan) {
      plan = job.global_plan();
    } else {
      const TerrainMap prior(world.mapped_heights());
      plan = plan_global_path(job.global_source, robot, job.global_seed, job.global_set, prior, task.start,
                              task.goal_x, task.goal_y);
    }
    global_ms = plan.wall_ms;
    if (!plan.error.empty()) {
      o.own_status = kGlobalPlanFailed;
      detail = "global source threw: " + plan.error;
      global_json["status"] = "exception";
    } else {
      global_json["status"] = to_string(plan.result.status);
      global_json["message"] = plan.result.message;
      if (plan.path) {
        o.global_path = plan.path;
        global_json["poses"] = plan.path->poses.size();
        global_json["length_m"] = plan.path->length();
        if (plan.attitude) {
          global_json["max_pitch_rad"] = plan.attitude->max_pitch_rad;
          global_json["max_roll_rad"] = plan.attitude->max_roll_rad;
        }
      } else {
        o.own_status = kGlobalPlanFailed;
        detail = "global plan: " + to_string(plan.result.status) + ": " + plan.result.message;
      }
    }
  } else if (job.global_source == "none") {
    global_json["status"] = "target_only";
  }
  if (!o.own_status) {
    task.global_path = o.global_path;
    try {
      o.result = run_episode(world, robot, task, *planner.planner, job.config);
    } catch (const std::exception& ex) {
      o.own_status = kEpisodeError;
      detail = ex.what();
    }
  }

  // The tracker's limits as the episode ran them (the planner's, unless mpc.limits = own).
  const EpisodeConfig ran = planner.planner ? with_planner_limits(job.config, *planner.planner) : job.config;
  o.summary = episode_summary(o.result, task, ran, job.world->contact, robot, p);
  if (o.own_status) {
    o.summary["status"] = *o.own_status;
    o.summary["success"] = false;
    o.summary["detail"] = detail;
    for (auto& [k, v] : o.summary["metrics"].items()) v = nullptr;
  }
  o.summary["local_planner"] = job.local_planner;
  // Only for a plugin, so that built-in planners' records stay as they were.
  if (const PluginInfo* plugin = find_plugin(PluginKind::kPlanner, job.local_planner))
    o.summary["local_planner_plugin"] =
        plugin_record(*plugin, job.planner_plugin_file.empty() ? plugin->file : job.planner_plugin_file);
  if (const PluginInfo* plugin = find_plugin(PluginKind::kGlobalPath, job.global_source))
    o.summary["global_path_plugin"] =
        plugin_record(*plugin, job.global_plugin_file.empty() ? plugin->file : job.global_plugin_file);
  o.summary["global_plan"] = global_json;
  o.summary["timing"]["global_plan_ms"] = global_ms;
  return o;
}

std::string resolve_recorded_file(const std::string& recorded, const std::string& summary_path, const char* field,
                                  const char* hint) {
  if (recorded.empty()) throw InputError(summary_path, field, "is empty" + std::string(hint));
  const fs::path r(recorded);
  if (r.is_absolute() || fs::exists(r)) return recorded;
  const fs::path run_json = fs::path(summary_path).parent_path().parent_path().parent_path() / "run.json";
  std::error_code ec;
  if (fs::is_regular_file(run_json, ec)) {
    try {
      const auto run = nlohmann::json::parse(read_input_file(run_json.string(), "run.json", 16u << 20));
      if (run.contains("experiment_file") && run["experiment_file"].is_string()) {
        const fs::path candidate = fs::path(run["experiment_file"].get<std::string>()).parent_path() / r;
        if (fs::exists(candidate)) return candidate.lexically_normal().string();
      }
    } catch (const nlohmann::json::exception&) {
    }
  }
  throw InputError(summary_path, field, "'" + excerpt(recorded) + "' is not found from here" + hint);
}

namespace {

const nlohmann::json& member(const nlohmann::json& j, const char* key, const std::string& file, const std::string& at) {
  if (!j.is_object() || !j.contains(key)) throw InputError(file, at + key, "missing: not a summary.json capbench can replay");
  return j[key];
}

std::string text_member(const nlohmann::json& j, const char* key, const std::string& file, const std::string& at = "") {
  const nlohmann::json& v = member(j, key, file, at);
  if (!v.is_string()) throw InputError(file, at + key, "is not a string");
  return v.get<std::string>();
}

std::uint64_t count_member(const nlohmann::json& j, const char* key, const std::string& file, const std::string& at = "") {
  const nlohmann::json& v = member(j, key, file, at);
  if (!v.is_number_unsigned()) throw InputError(file, at + key, "is not an unsigned integer");
  return v.get<std::uint64_t>();
}

std::vector<double> numbers_member(const nlohmann::json& j, const char* key, const std::string& file,
                                   std::size_t min_n, std::size_t max_n) {
  const nlohmann::json& v = member(j, key, file, "");
  if (!v.is_array() || v.size() < min_n || v.size() > max_n)
    throw InputError(file, key, "needs " + std::to_string(min_n) + " to " + std::to_string(max_n) + " numbers");
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) throw InputError(file, key, "needs numbers");
    out.push_back(x.get<double>());
  }
  return out;
}

// A recorded JSON object as a strict YAML mapping (JSON is YAML), for the settings'
// own readers and their messages.
YamlReader as_yaml(const nlohmann::json& j, const std::string& file, const std::string& at) {
  return YamlReader(YAML::Load(j.dump()), file, at);
}

std::string resolve_world_file(const std::string& recorded, const std::string& summary_path) {
  return resolve_recorded_file(recorded, summary_path, "world_file", " (give the world with --world FILE)");
}

// The plugin file the record `s` names under `key` (local_planner_plugin,
// global_path_plugin), as recorded; the plugin found as the world file is, loaded, and
// checked: its content hash must be the recorded one, its name the record's `name`
// (field `name_field`). "" when the record has no such key (a built-in one).
std::string recorded_plugin(const nlohmann::json& s, const std::string& key, PluginKind kind, const std::string& name,
                            const char* name_field, const std::string& f) {
  if (!s.contains(key)) return "";
  const nlohmann::json& pj = s[key];
  const std::string at = key + ".";
  const std::string recorded = text_member(pj, "file", f, at);
  const std::string hash = text_member(pj, "hash", f, at);
  const std::string file = resolve_recorded_file(recorded, f, (at + "file").c_str(), "");
  const PluginInfo& info = [&]() -> const PluginInfo& {
    try {
      return load_plugin(file, kind, "");
    } catch (const InputError& e) {
      throw InputError(f, at + "file", e.what());
    }
  }();
  if (info.hash != hash)
    throw InputError(f, at + "hash",
                     "'" + info.file + "' is not the plugin the episode ran with (content hash " + info.hash +
                         ", recorded " + hash + ")");
  if (info.name != name)
    throw InputError(f, name_field, "'" + name + "' is not the name of the plugin " + info.file);
  return recorded;
}

}  // namespace

EpisodeRecord read_episode_record(const std::string& summary_path, const std::string& world_file) {
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(read_input_file(summary_path, "--replay", 16u << 20));
  } catch (const nlohmann::json::exception&) {
    throw InputError(summary_path, "", "is not valid JSON");
  }
  const std::string& f = summary_path;
  EpisodeRecord r;
  r.world_hash = text_member(s, "world_hash", f);
  r.world_file = world_file.empty() ? resolve_world_file(text_member(s, "world_file", f), f) : world_file;
  r.seed = count_member(s, "seed", f);
  r.planner = text_member(s, "planner", f);
  r.local_planner = text_member(s, "local_planner", f);
  r.global = text_member(s, "global", f);
  r.planner_plugin_file = recorded_plugin(s, "local_planner_plugin", PluginKind::kPlanner, r.local_planner,
                                          "local_planner", f);

  r.task.name = text_member(s, "task", f);
  const auto start = numbers_member(s, "start", f, 3, 3);
  r.task.start = {start[0], start[1], start[2]};
  const auto goal = numbers_member(s, "goal", f, 2, 3);
  r.task.goal_x = goal[0];
  r.task.goal_y = goal[1];
  if (goal.size() > 2) r.task.goal_yaw = goal[2];

  const nlohmann::json& c = member(s, "config", f, "");
  const YamlReader cr = as_yaml(c, f, "config");
  settings::read_yaml(cr, settings::of(r.config));
  r.config.validate(f);
  if (!c.contains("ground"))
    throw InputError(f, "config.ground", "missing: recorded before the ground's friction was (replay needs it)");
  if (!c["ground"].is_object()) throw InputError(f, "config.ground", "is not an object");
  settings::read_yaml(cr, [&r](settings::Visitor& v) { v.group("ground", settings::of(r.ground)); });
  nlohmann::json robot = member(c, "robot", f, "config.");
  if (!robot.is_object()) throw InputError(f, "config.robot", "is not an object");
  if (robot.contains("file") && robot["file"].is_string()) r.robot_file = robot["file"].get<std::string>();
  if (robot.contains("file_hash") && robot["file_hash"].is_string())
    r.robot_file_hash = robot["file_hash"].get<std::string>();
  robot.erase("file");
  robot.erase("file_hash");
  // Beside the settings: the URDF's provenance and inertia tensor, recorded only for a
  // robot that has them (episode_summary, to_json(RobotSpec)).
  std::string urdf, urdf_hash;
  if (robot.contains("urdf")) urdf = text_member(robot, "urdf", f, "config.robot.");
  if (robot.contains("urdf_hash")) urdf_hash = text_member(robot, "urdf_hash", f, "config.robot.");
  std::vector<double> inertia;
  if (robot.contains("inertia")) {
    const nlohmann::json& v = robot["inertia"];
    const char* six = "needs six numbers: ixx, iyy, izz, ixy, ixz, iyz [kg m^2]";
    if (!v.is_array() || v.size() != 6) throw InputError(f, "config.robot.inertia", six);
    for (const auto& x : v) {
      if (!x.is_number()) throw InputError(f, "config.robot.inertia", six);
      inertia.push_back(x.get<double>());
    }
    check_inertia(inertia, f, "config.robot.inertia");
  }
  for (const char* key : {"urdf", "urdf_hash", "inertia"}) robot.erase(key);
  r.robot = read_robot(as_yaml(robot, f, "config.robot"));
  r.robot.inertia = inertia;
  r.robot.source.urdf_given = urdf;
  r.robot.source.urdf_hash = urdf_hash;
  const nlohmann::json& planner = member(c, "planner", f, "config.");
  if (!planner.is_object()) throw InputError(f, "config.planner", "is not an object");
  recorded_settings(planner, r.local_planner + ".", r.planner_set);

  const nlohmann::json& g = member(s, "global_plan", f, "");
  r.global_source = text_member(g, "source", f, "global_plan.");
  r.global_seed = count_member(g, "seed", f, "global_plan.");
  r.global_plugin_file =
      recorded_plugin(s, "global_path_plugin", PluginKind::kGlobalPath, r.global_source, "global_plan.source", f);
  if (g.contains("config")) {
    if (!g["config"].is_object()) throw InputError(f, "global_plan.config", "is not an object");
    // A plugin's keys carry its name, as it took them.
    recorded_settings(g["config"], r.global_plugin_file.empty() ? "" : r.global_source + ".", r.global_set);
  }
  // The recorded configs as the factories read them: a key no declaration knows is bad
  // input here, not an episode status.
  try {
    (void)local_planner_config(r.local_planner, r.robot, r.planner_set);
    (void)resolved_global_config(r.global_source, r.robot, r.global_set);
  } catch (const InputError& e) {
    throw InputError(f, e.field(), e.rule());
  }
  return r;
}

EpisodeJob replay_job(const EpisodeRecord& record, const World& world) {
  if (world_content_hash(world) != record.world_hash)
    throw InputError(record.world_file, "",
                     "is not the world the episode ran on (content hash " + world_content_hash(world) + ", recorded " +
                         record.world_hash + ")");
  EpisodeJob job;
  job.world = &world;
  job.robot = &record.robot;
  job.task = record.task;
  job.config = record.config;
  job.local_planner = record.local_planner;
  job.planner_set = record.planner_set;
  job.planner_plugin_file = record.planner_plugin_file;
  job.global_source = record.global_source;
  job.global_plugin_file = record.global_plugin_file;
  job.global_set = record.global_set;
  job.global_seed = record.global_seed;
  EpisodeProvenance& p = job.provenance;
  p.world_name = world.name;
  p.world_file = record.world_file;
  p.world_hash = record.world_hash;
  p.suite = suite_record(world, record.task.name);
  p.robot_file = record.robot_file;
  p.robot_file_hash = record.robot_file_hash;
  p.planner = record.planner;
  p.global = record.global;
  p.seed = record.seed;
  return job;
}

void write_episode_folder(const std::string& dir, const EpisodeOutcome& o) {
  if (o.own_status) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw std::runtime_error("cannot create output directory " + dir);
    write_text_atomic((fs::path(dir) / "summary.json").string(), o.summary.dump(2) + "\n");
  } else {
    write_episode_output(dir, o.result, o.summary);
  }
  if (o.global_path) {
    std::string csv = "k,x,y,yaw\n";
    char buf[96];
    for (std::size_t k = 0; k < o.global_path->poses.size(); ++k) {
      const Pose2& q = o.global_path->poses[k];
      std::snprintf(buf, sizeof buf, "%zu,%.9g,%.9g,%.9g\n", k, q.x, q.y, q.yaw);
      csv += buf;
    }
    write_text_atomic((fs::path(dir) / "global_path.csv").string(), csv);
  }
}

}  // namespace capbench
