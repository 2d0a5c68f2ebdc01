#pragma once
// Local planners and global path sources by name, the built-in ones and the loaded
// plugins', so that the CLI, the experiment sweeps and the Python module build them the
// same way and the baselines can be added in one place.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/planners/types.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

struct LocalPlannerInstance {
  std::unique_ptr<LocalPlanner> planner;
  nlohmann::ordered_json config;  // the fully resolved config, for summary.json
};

// Known names: see local_planner_names() (the built-in planners and the loaded plugins). overrides: (KEY, VALUE) pairs with KEY prefixed by the planner
// name ("cap.w_capsize", "cap.model" = contact | paper). Throws
// InputError("<cli>", "--planner", ...) for an unknown name and
// InputError("<cli>", KEY, ...) for an unknown key or a bad value.
LocalPlannerInstance make_local_planner(const std::string& name, const RobotSpec& robot,
                                        const std::vector<std::pair<std::string, std::string>>& overrides);

// make_local_planner(...).config, checked as make_local_planner checks it, without making
// a plugin's planner: validation before a run, where a plugin's planner that cannot be
// made must become the status of its episodes, as a built-in planner's would.
nlohmann::ordered_json local_planner_config(const std::string& name, const RobotSpec& robot,
                                            const std::vector<std::pair<std::string, std::string>>& overrides);

// The built-in planners' names, then the loaded plugins'.
std::vector<std::string> local_planner_names();

// ---- global path sources by name: the built-in ones (baselines/global_sources.hpp:
// hybrid_astar, pf_rrt, none) and the loaded global-path plugins ----

// The built-in sources' names, then the loaded global-path plugins'.
std::vector<std::string> known_global_sources();

// make_global_path_source for a built-in source (overrides without prefix, nullptr for
// "none"), or the source of the loaded global-path plugin `name` (overrides
// "<name>.KEY" = VALUE, set and validated as a planner plugin's). Throws as
// make_global_path_source (InputError("<cli>", "--global", ...) for an unknown name,
// InputError("<cli>", KEY, ...) for a bad setting); what a plugin's make_source throws
// passes through, and a plugin that makes no source is a std::runtime_error.
std::unique_ptr<GlobalPathSource> make_global_source(const std::string& name, const RobotSpec& robot,
                                                     std::uint64_t seed, const ParamOverrides& overrides);

// make_global_source's resolved config (global_source_config for a built-in one), checked
// as make_global_source checks it, without making a plugin's source: validation before a
// run, where a source that cannot be made must become the status of its episodes.
nlohmann::ordered_json resolved_global_config(const std::string& name, const RobotSpec& robot,
                                              const ParamOverrides& overrides);

// The "<source>.KEY" settings of `set` when `source` is a loaded global-path plugin (its
// keys carry its name, as a planner plugin's do), moved out of `set` in order; none for a
// built-in source. For the callers that take a planner's and a source's settings in one
// list (`capbench episode --set`, the Python module).
ParamOverrides take_global_plugin_settings(const std::string& source, ParamOverrides& set);

// ---- plugins of both kinds (plugin.cpp; the plugin's side is plugin.hpp) ----

enum class PluginKind { kPlanner, kGlobalPath };
std::string to_string(PluginKind k);  // "planner", "global-path"

struct PluginInfo {
  PluginKind kind = PluginKind::kPlanner;
  std::string name;         // the descriptor's: the planner's or source's name and its settings' prefix
  std::string file;         // absolute, normalised path of the shared object
  std::string hash;         // file_content_hash of its bytes (16 hex digits)
  std::string description;
  std::string capbench_version;  // the version it says it was built against
  int abi_version = 0;
};

// Loads the shared object at `path` (dlopen, then dlsym of kPlannerPluginSymbol and
// kGlobalPathPluginSymbol) and registers each plugin it defines under its name, for
// make_local_planner / make_global_source and every caller of them; returns them, the
// planner first. The same file loaded again is the same plugins (never unloaded: a
// planner abandoned past the wall-clock limit may still run its code). Throws
// InputError(path, field, ...) (field: the option, or empty) for a missing file, a file
// that is not a shared object, neither symbol, a missing or undefined symbol of its
// own, another ABI version, a bad name, or a name already taken (a built-in planner's or
// source's, a settings group's, or another plugin's).
std::vector<PluginInfo> load_plugins(const std::string& path, const std::string& field);

// load_plugins, for the plugin of `kind` the file must define (refused when it has none).
const PluginInfo& load_plugin(const std::string& path, PluginKind kind, const std::string& field);

// The loaded plugin of `kind` called `name`; null when none is.
const PluginInfo* find_plugin(PluginKind kind, const std::string& name);

// The settings of a loaded plugin at their defaults, for listings.
std::vector<settings::Row> plugin_rows(const PluginInfo& p);

// The summary.json record of a plugin (local_planner_plugin, global_path_plugin):
// {"name", "file" (as given), "hash", "abi_version", "capbench_version"}.
nlohmann::ordered_json plugin_record(const PluginInfo& p, const std::string& file_as_recorded);

}  // namespace capbench
