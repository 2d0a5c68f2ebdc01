#include "capbench/experiments/experiment.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <tuple>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/experiments/episode_output.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

namespace fs = std::filesystem;

namespace {

// A mapping of scalar KEY: VALUE pairs, in file order.
KeyValues read_key_values(const YamlReader& r, const std::string& key) {
  r.mark_used(key);
  KeyValues out;
  if (!r.has(key)) return out;
  const YAML::Node n = r.node()[key];
  if (!n.IsMap()) r.fail(key, "expected a mapping of KEY: VALUE");
  std::set<std::string> seen;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (!it->second.IsScalar()) r.fail(key, "'" + excerpt(k) + "': expected a scalar value");
    if (!seen.insert(k).second) r.fail(key, "'" + excerpt(k) + "' is given twice");
    out.emplace_back(k, it->second.Scalar());
  }
  return out;
}

// Re-throws a factory's "<cli>" error as an error of this file and field.
template <class F>
void as_file_error(const YamlReader& r, const std::string& key, F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.field().empty() ? e.rule() : e.field() + ": " + e.rule();
    r.fail(key, what);
  }
}

// The name an entry goes by: its built-in `key` (source, planner), or the name of the
// plugin of `kind` its `plugin: FILE` names (relative to the experiment file), whose
// absolute path and content hash are returned in *file and *hash.
std::string builtin_or_plugin(const YamlReader& entry, const char* key, PluginKind kind, const fs::path& base,
                              std::string* file, std::string* hash) {
  if (!entry.has("plugin")) return entry.get_string(key);
  if (entry.has(key)) entry.fail("plugin", std::string("give either ") + key + " or plugin, not both");
  const fs::path f = entry.get_string("plugin");
  *file = (f.is_absolute() ? f : base / f).lexically_normal().string();
  try {
    const PluginInfo info = load_plugin(*file, kind, "");
    *hash = info.hash;
    return info.name;
  } catch (const InputError& err) {
    entry.fail("plugin", err.what());
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

Experiment load_experiment(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Experiment e;
  e.file = fs::absolute(path).lexically_normal().string();
  const YamlReader r(root, e.file);
  e.name = r.get_path_name("name");
  e.description = r.get_string("description", "");
  e.seed = r.get_u64("seed", 1);
  e.repetitions = r.get_int("repetitions");
  if (e.repetitions < 1) r.fail("repetitions", "= " + std::to_string(e.repetitions) + ": must be >= 1");
  if (e.repetitions > 10000) r.fail("repetitions", "= " + std::to_string(e.repetitions) + ": must be <= 10000");

  settings::read_yaml(r, [&e](settings::Visitor& v) { v.group("variation", settings::of(e.variation)); });

  e.settings = read_key_values(r, "settings");
  for (const auto& kv : e.settings) {
    const std::string& k = kv.first;  // not a structured binding: clang 14 cannot capture those
    const std::string& val = kv.second;
    bool known = false;
    GroundContact probe;  // checked here, applied to each world below
    as_file_error(r, "settings", [&] {
      known = apply_episode_setting(e.episode, k, val) || apply_ground_setting(probe, k, val);
    });
    if (!known) r.fail("settings", "'" + excerpt(k) + "': only episode.*, sim.*, mpc.* and ground.* keys belong here (planner keys go under planners[].set)");
    if (k == "sim.seed" || k == "sim.map_noise_m" || k == "sim.imu_noise_rad")
      r.fail("settings", "'" + excerpt(k) + "' is set per repetition: use seed and variation instead");
  }
  e.episode.sim.map_noise_m = e.variation.map_noise_m;
  e.episode.sim.imu_noise_rad = e.variation.imu_noise_rad;
  as_file_error(r, "settings", [&] { e.episode.validate(e.file); });

  const fs::path base = fs::path(e.file).parent_path();
  const auto worlds = r.children("worlds");
  if (worlds.empty()) r.fail("worlds", "needs at least one world");
  std::set<std::string> world_names;
  for (const YamlReader& w : worlds) {
    ExperimentWorld ew;
    const fs::path f = w.get_string("file");
    ew.file = (f.is_absolute() ? f : base / f).lexically_normal().string();
    try {
      ew.world = load_world(ew.file);
      ew.robot = load_robot(ew.world.robot_file);
      for (const auto& [k, val] : e.settings) apply_ground_setting(ew.world.contact, k, val);
    } catch (const InputError& err) {
      w.fail("file", "'" + ew.file + "': " + err.what());
    }
    if (!world_names.insert(ew.world.name).second) w.fail("file", "world '" + ew.world.name + "' is listed twice");
    w.mark_used("tasks");
    std::vector<std::string> tasks;
    if (w.has("tasks")) {
      const YAML::Node tn = w.node()["tasks"];
      if (!tn.IsSequence() || tn.size() == 0) w.fail("tasks", "expected a non-empty list of task names");
      for (std::size_t i = 0; i < tn.size(); ++i) {
        if (!tn[i].IsScalar()) w.fail("tasks", "expected task names");
        tasks.push_back(tn[i].Scalar());
      }
    } else {
      tasks.push_back("default");
    }
    std::set<std::string> seen;
    for (std::string& t : tasks) {
      if (ew.world.tasks.empty()) w.fail("tasks", "world '" + ew.world.name + "' has no task");
      if (t == "default" && !ew.world.tasks.empty()) t = ew.world.tasks.front().name;
      as_file_error(w, "tasks", [&] { (void)ew.world.task(t); });
      if (!seen.insert(t).second) w.fail("tasks", "task '" + excerpt(t) + "' is listed twice");
      const Task& task = ew.world.task(t);
      as_file_error(w, "tasks", [&] { ew.world.check_position(task.start.x, task.start.y, 0.0, "tasks." + t + ".start"); });
    }
    ew.tasks = tasks;
    w.finish();
    e.worlds.push_back(std::move(ew));
  }

  const auto globals = r.children("global_sources");
  if (globals.empty()) r.fail("global_sources", "needs at least one entry (use {source: none} for target only)");
  std::set<std::string> global_names;
  for (const YamlReader& g : globals) {
    ExperimentGlobal eg;
    eg.source = builtin_or_plugin(g, "source", PluginKind::kGlobalPath, base, &eg.plugin, &eg.plugin_hash);
    eg.name = g.get_path_name("name", eg.source);
    eg.set = read_key_values(g, "set");
    const auto known = known_global_sources();
    bool ok = false;
    for (const auto& k : known) ok = ok || k == eg.source;
    if (!ok) g.fail("source", "unknown global path source '" + excerpt(eg.source) + "' (known: " + join(known) + ")");
    if (!global_names.insert(eg.name).second) g.fail("name", "duplicate global source name '" + eg.name + "'");
    for (const auto& ew : e.worlds)
      as_file_error(g, "set", [&] {
        // A plugin's source is not made here: one that cannot be made is its episodes' status.
        if (eg.plugin.empty()) (void)make_global_path_source(eg.source, ew.robot, 0, eg.set);
        else (void)resolved_global_config(eg.source, ew.robot, eg.set);
      });
    g.finish();
    e.globals.push_back(std::move(eg));
  }

  const auto planners = r.children("planners");
  if (planners.empty()) r.fail("planners", "needs at least one planner");
  std::set<std::string> planner_names;
  for (const YamlReader& p : planners) {
    ExperimentPlanner ep;
    ep.planner = builtin_or_plugin(p, "planner", PluginKind::kPlanner, base, &ep.plugin, &ep.plugin_hash);
    ep.name = p.get_path_name("name", ep.planner);
    for (auto& [k, val] : read_key_values(p, "set")) {
      if (k.rfind(ep.planner + ".", 0) == 0 || (k.rfind("mpc.", 0) != 0 && k.rfind("episode.", 0) != 0))
        ep.set.emplace_back(k, val);  // the planner's own, or refused by its factory below
      else
        ep.episode_set.emplace_back(k, val);
    }
    ep.episode = e.episode;
    for (const auto& kv : ep.episode_set) {
      const std::string& k = kv.first;
      const std::string& val = kv.second;
      as_file_error(p, "set", [&] { (void)apply_episode_setting(ep.episode, k, val); });
    }
    as_file_error(p, "set", [&] { ep.episode.validate(e.file); });
    const auto known = local_planner_names();
    bool ok = false;
    for (const auto& k : known) ok = ok || k == ep.planner;
    if (!ok) p.fail("planner", "unknown local planner '" + excerpt(ep.planner) + "' (known: " + join(known) + ")");
    if (!planner_names.insert(ep.name).second) p.fail("name", "duplicate planner name '" + ep.name + "'");
    for (const auto& ew : e.worlds)
      as_file_error(p, "set", [&] { (void)local_planner_config(ep.planner, ew.robot, ep.set); });
    p.finish();
    e.planners.push_back(std::move(ep));
  }
  if (r.has("snapshots")) {
    const YamlReader sr = r.child("snapshots");
    sr.mark_used("at");
    const YAML::Node at = sr.node()["at"];
    if (!at || !at.IsSequence() || at.size() == 0) sr.fail("at", "expected a non-empty list of times [s] or 'event'");
    std::string list;
    for (std::size_t i = 0; i < at.size(); ++i) {
      if (!at[i].IsScalar()) sr.fail("at", "expected times [s] or 'event'");
      list += (i ? "," : "") + at[i].Scalar();
    }
    e.snapshots.camera = sr.get_string("camera", e.snapshots.camera);
    const std::string size = sr.get_string("size", "1280x720");
    e.snapshots.pies = sr.get_int("pies", e.snapshots.pies);
    e.snapshots.arrows = sr.get_int("arrows", e.snapshots.arrows);
    e.snapshots.samples = sr.get_int("samples", e.snapshots.samples);
    try {
      e.snapshots.at = parse_snapshot_times(list, e.file, "at");
      std::tie(e.snapshots.width, e.snapshots.height) = parse_image_size(size, e.file, "size");
      e.snapshots.validate(e.file, "");
    } catch (const InputError& err) {
      sr.fail(err.field(), err.rule());
    }
    sr.finish();
  } else {
    r.mark_used("snapshots");
  }
  r.finish();
  return e;
}

void ExperimentVariation::fields(settings::Visitor& v) {
  using settings::closed;
  v.number("start_xy_m", start_xy_m, closed("m", 0, 10, "half-width of the uniform start position jitter per axis"));
  v.number("start_yaw_rad", start_yaw_rad, closed("rad", 0, M_PI, "half-width of the uniform start heading jitter"));
  v.number("map_noise_m", map_noise_m, closed("m", 0, 10, "std dev of the mapped height noise (sim.map_noise_m)"));
  v.number("imu_noise_rad", imu_noise_rad, closed("rad", 0, 1, "std dev of the attitude noise (sim.imu_noise_rad)"));
}

std::uint64_t terrain_content_hash(const Heightfield& h) {
  // The exact bits of the grid and of every height: any change of terrain changes it.
  const GridGeometry& g = h.geometry();
  std::string bytes;
  bytes.reserve(h.data().size() * sizeof(double) + 64);
  const auto put = [&bytes](const auto& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(g.origin_x), put(g.origin_y), put(g.resolution), put(g.nx), put(g.ny);
  bytes.append(reinterpret_cast<const char*>(h.data().data()), h.data().size() * sizeof(double));
  return fnv1a64(bytes);
}

namespace {

nlohmann::ordered_json key_values_json(const KeyValues& kv) {
  nlohmann::ordered_json set = nlohmann::ordered_json::object();
  for (const auto& [k, v] : kv) set[k] = v;
  return set;
}

// A world as far as it can change an episode: by content, not by path, so that the
// same experiment run from two checkouts still merges.
nlohmann::ordered_json world_json(const ExperimentWorld& w) {
  const GridGeometry& g = w.world.ground.geometry();
  nlohmann::ordered_json tasks = nlohmann::ordered_json::array();
  for (const auto& t : w.tasks) {
    const Task& task = w.world.task(t);
    tasks.push_back({{"name", t},
                     {"start", {task.start.x, task.start.y, task.start.yaw}},
                     {"goal", {task.goal_x, task.goal_y}},
                     {"goal_yaw", task.goal_yaw ? nlohmann::ordered_json(*task.goal_yaw) : nlohmann::ordered_json()}});
  }
  nlohmann::ordered_json trees = nlohmann::ordered_json::array();
  for (const Tree& t : w.world.trees)
    trees.push_back({t.x, t.y, t.radius, t.height, fs::path(t.mesh).filename().string()});
  return {{"name", w.world.name},
          {"file", fs::path(w.file).filename().string()},
          {"terrain",
           {{"grid", {g.nx, g.ny}},
            {"origin", {g.origin_x, g.origin_y}},
            {"resolution", g.resolution},
            {"content_hash", hex16(terrain_content_hash(w.world.ground))}}},
          {"trees", trees},
          {"ground", settings::to_json(settings::of(w.world.contact))},
          {"robot", to_json(w.robot)},
          {"tasks", tasks}};
}

}  // namespace

std::string file_content_hash(const std::string& path) {
  try {
    return hex16(fnv1a64(read_input_file(path, "file", 16u << 20)));
  } catch (const InputError&) {
    return "";
  }
}

std::string world_content_hash(const World& w) {
  nlohmann::ordered_json j;
  j["terrain"] = hex16(terrain_content_hash(w.ground));
  nlohmann::ordered_json trees = nlohmann::ordered_json::array();
  for (const Tree& t : w.trees) trees.push_back({t.x, t.y, t.radius, t.height});
  j["trees"] = trees;
  return hex16(fnv1a64(j.dump()));
}

nlohmann::ordered_json Experiment::resolved() const {
  nlohmann::ordered_json j;
  j["name"] = name;
  j["description"] = description;
  j["seed"] = seed;
  j["repetitions"] = repetitions;
  j["variation"] = settings::to_json(settings::of(variation));
  nlohmann::ordered_json ep = to_json(episode);
  ep["sim"].erase("seed");  // per episode
  j["episode"] = ep;
  nlohmann::ordered_json ws = nlohmann::ordered_json::array();
  for (const auto& w : worlds) ws.push_back(world_json(w));
  j["worlds"] = ws;
  nlohmann::ordered_json gs = nlohmann::ordered_json::array();
  for (const auto& g : globals) {
    // As a planner's, a source's resolved config depends on the robot: one per world.
    nlohmann::ordered_json configs = nlohmann::ordered_json::object();
    for (const auto& w : worlds) configs[w.world.name] = resolved_global_config(g.source, w.robot, g.set);
    nlohmann::ordered_json entry = {{"name", g.name}, {"source", g.source}};
    // A plugin by its content, only for plugin entries (as a planner's).
    if (!g.plugin.empty()) entry["plugin_hash"] = g.plugin_hash;
    entry["set"] = key_values_json(g.set);
    entry["config"] = configs;
    gs.push_back(entry);
  }
  j["global_sources"] = gs;
  nlohmann::ordered_json ps = nlohmann::ordered_json::array();
  for (const auto& p : planners) {
    // A planner's resolved config depends on the robot it drives: one per world.
    nlohmann::ordered_json configs = nlohmann::ordered_json::object();
    for (const auto& w : worlds) configs[w.world.name] = local_planner_config(p.planner, w.robot, p.set);
    nlohmann::ordered_json entry = {{"name", p.name}, {"planner", p.planner}};
    // A plugin by its content, not its path (as a world): only for plugin entries, so
    // that the records and hashes of built-in ones stay as they were.
    if (!p.plugin.empty()) entry["plugin_hash"] = p.plugin_hash;
    entry["set"] = key_values_json(p.set);
    // Only where given, so that the records (and hashes) of entries without stay as they were.
    if (!p.episode_set.empty()) entry["episode_set"] = key_values_json(p.episode_set);
    entry["config"] = configs;
    ps.push_back(entry);
  }
  j["planners"] = ps;
  return j;
}

std::string first_difference(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b, const std::string& at) {
  if (a == b) return "";
  const std::string here = at.empty() ? "<root>" : at;
  if (a.type() != b.type()) return here;
  if (a.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string sub = at.empty() ? k : at + "." + k;
      if (!b.contains(k)) return sub;
      if (std::string d = first_difference(v, b[k], sub); !d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return at.empty() ? k : at + "." + k;
    return here;
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
      if (std::string d = first_difference(a[i], b[i], at + "[" + std::to_string(i) + "]"); !d.empty()) return d;
    return here;  // lengths differ
  }
  return here;
}

std::string Experiment::hash() const { return hex16(fnv1a64(resolved().dump())); }

}  // namespace capbench
