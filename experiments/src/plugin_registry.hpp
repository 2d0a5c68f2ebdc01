#pragma once
// What planner_factory.cpp asks of the loaded plugins (plugin.cpp).
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "capbench/experiments/planner_factory.hpp"

namespace capbench {

// The names of the loaded plugins of `kind`, sorted.
std::vector<std::string> plugin_names(PluginKind kind);

// The resolved settings of the loaded plugin `name` of `kind` with `overrides`
// ("<name>.KEY" = VALUE); throws InputError("<cli>", "<name>.KEY", ...) as a built-in
// planner's or source's factory.
nlohmann::ordered_json plugin_config(PluginKind kind, const std::string& name,
                                     const std::vector<std::pair<std::string, std::string>>& overrides);

// Its planner; what the plugin's make_planner throws passes through.
LocalPlannerInstance make_plugin_planner(const std::string& name, const RobotSpec& robot,
                                         const std::vector<std::pair<std::string, std::string>>& overrides);

// Its global path source; what the plugin's make_source throws passes through.
std::unique_ptr<GlobalPathSource> make_plugin_global_source(const std::string& name, const RobotSpec& robot,
                                                            std::uint64_t seed,
                                                            const std::vector<std::pair<std::string, std::string>>& overrides);

}  // namespace capbench
