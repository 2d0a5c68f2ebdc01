#include "capbench/experiments/planner_factory.hpp"

#include <vector>

#include "capbench/baselines/putn_planner.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/baselines/uneven_planner.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/settings.hpp"
#include "plugin_registry.hpp"

namespace capbench {

namespace {

// Overrides without the "<name>." prefix, with `first` (a preset) applied before the rest.
template <typename F>
void apply_overrides(const std::vector<std::pair<std::string, std::string>>& overrides, std::size_t prefix,
                     const std::string& first, F&& set) {
  for (const auto& [key, value] : overrides)
    if (key.substr(prefix) == first) set(key.substr(prefix), value);
  for (const auto& [key, value] : overrides)
    if (key.substr(prefix) != first) set(key.substr(prefix), value);
}

LocalPlannerInstance make_cap(const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  CapConfig cfg;
  apply_overrides(overrides, 4, "preset", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  const RobotModel model = RobotModel::preset(cfg.model, robot);
  model.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<CapPlanner>(model, cfg);
  // Every declared field under the key --set reads (the model's [w, l, h] follow from
  // `model` and the robot the summary records).
  out.config = settings::to_json(settings::of(cfg));
  return out;
}

// The baselines' resolved configs: every declared field under the key --set reads
// (without the planner prefix), nested configs as sub-objects (putn's "tree",
// uneven's "front"), TEB's preset among them.
LocalPlannerInstance make_teb(const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  TebPlannerConfig cfg;
  apply_overrides(overrides, 4, "preset", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<TebPlanner>(cfg, RobotModel::from_robot(robot));
  out.config = settings::to_json(settings::of(cfg));
  return out;
}

LocalPlannerInstance make_putn(const RobotSpec& robot, const std::vector<std::pair<std::string, std::string>>& overrides) {
  PutnConfig cfg;
  apply_overrides(overrides, 5, "", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<PutnPlanner>(robot, cfg);
  out.config = settings::to_json(settings::of(cfg));
  return out;
}

LocalPlannerInstance make_uneven(const RobotSpec& robot,
                                 const std::vector<std::pair<std::string, std::string>>& overrides) {
  UnevenConfig cfg;
  apply_overrides(overrides, 7, "", [&](const std::string& k, const std::string& v) { cfg.set(k, v); });
  cfg.validate();
  LocalPlannerInstance out;
  out.planner = std::make_unique<UnevenPlanner>(robot, cfg);
  out.config = settings::to_json(settings::of(cfg));
  return out;
}

}  // namespace

std::vector<std::string> local_planner_names() {
  std::vector<std::string> names = {"cap", "teb", "putn", "uneven"};
  for (auto& n : plugin_names(PluginKind::kPlanner)) names.push_back(std::move(n));
  return names;
}

namespace {

// Every key "<name>.KEY"; `what` and `others` for the message ("planner", the other
// keys its caller takes beside).
void check_prefixes(const std::string& what, const std::string& name, const std::string& others,
                    const std::vector<std::pair<std::string, std::string>>& overrides) {
  for (const auto& [key, value] : overrides) {
    if (key.rfind(name + ".", 0) != 0)
      throw InputError("<cli>", key, "not a setting of " + what + " '" + name + "' (use " + name + ".KEY" + others + ")");
  }
}

void check_planner_prefixes(const std::string& name, const std::vector<std::pair<std::string, std::string>>& overrides) {
  check_prefixes("planner", name, ", episode.KEY, sim.KEY or mpc.KEY", overrides);
}

[[noreturn]] void unknown_planner(const std::string& name) {
  std::string known;
  for (const auto& n : local_planner_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("<cli>", "--planner", "unknown planner '" + name + "' (known: " + known + "; or --planner-plugin FILE)");
}

}  // namespace

LocalPlannerInstance make_local_planner(const std::string& name, const RobotSpec& robot,
                                        const std::vector<std::pair<std::string, std::string>>& overrides) {
  check_planner_prefixes(name, overrides);
  if (name == "cap") return make_cap(robot, overrides);
  if (name == "teb") return make_teb(robot, overrides);
  if (name == "putn") return make_putn(robot, overrides);
  if (name == "uneven") return make_uneven(robot, overrides);
  if (find_plugin(PluginKind::kPlanner, name)) return make_plugin_planner(name, robot, overrides);
  unknown_planner(name);
}

nlohmann::ordered_json local_planner_config(const std::string& name, const RobotSpec& robot,
                                            const std::vector<std::pair<std::string, std::string>>& overrides) {
  if (find_plugin(PluginKind::kPlanner, name)) {
    check_planner_prefixes(name, overrides);
    return plugin_config(PluginKind::kPlanner, name, overrides);
  }
  return make_local_planner(name, robot, overrides).config;
}

std::vector<std::string> known_global_sources() {
  std::vector<std::string> names = global_source_names();
  for (auto& n : plugin_names(PluginKind::kGlobalPath)) names.push_back(std::move(n));
  return names;
}

namespace {

// A loaded global-path plugin's name, its overrides checked; false for any other name
// (the built-in factory's to judge).
bool global_plugin(const std::string& name, const ParamOverrides& overrides) {
  if (!find_plugin(PluginKind::kGlobalPath, name)) return false;
  check_prefixes("global path source", name, "", overrides);
  return true;
}

void check_builtin_source(const std::string& name) {
  for (const auto& n : global_source_names())
    if (n == name) return;
  std::string known;
  for (const auto& n : known_global_sources()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("<cli>", "--global", "unknown global path source '" + excerpt(name) + "' (known: " + known +
                                            "; or --global-plugin FILE)");
}

}  // namespace

std::unique_ptr<GlobalPathSource> make_global_source(const std::string& name, const RobotSpec& robot,
                                                     std::uint64_t seed, const ParamOverrides& overrides) {
  if (global_plugin(name, overrides)) return make_plugin_global_source(name, robot, seed, overrides);
  check_builtin_source(name);
  return make_global_path_source(name, robot, seed, overrides);
}

ParamOverrides take_global_plugin_settings(const std::string& source, ParamOverrides& set) {
  ParamOverrides out;
  if (!find_plugin(PluginKind::kGlobalPath, source)) return out;
  const auto is_source = [&](const auto& kv) { return kv.first.rfind(source + ".", 0) == 0; };
  for (const auto& kv : set)
    if (is_source(kv)) out.push_back(kv);
  std::erase_if(set, is_source);
  return out;
}

nlohmann::ordered_json resolved_global_config(const std::string& name, const RobotSpec& robot,
                                              const ParamOverrides& overrides) {
  if (global_plugin(name, overrides)) return plugin_config(PluginKind::kGlobalPath, name, overrides);
  check_builtin_source(name);
  return global_source_config(name, robot, overrides);
}

}  // namespace capbench
