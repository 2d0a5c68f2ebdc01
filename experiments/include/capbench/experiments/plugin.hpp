#pragma once
// Planners and global path sources of your own, built outside capbench as shared objects
// and loaded at run time. Two kinds, one loader (experiments/src/plugin.cpp):
//   - a local planner (the LocalPlanner interface CAP and the baselines implement):
//     `capbench episode --planner-plugin FILE`, an experiment's planner entry
//     `{plugin: FILE, set: {NAME.KEY: VALUE}}`;
//   - a global path source (the GlobalPathSource interface of Hybrid A* and PF-RRT*):
//     `capbench episode --global-plugin FILE`, an experiment's global_sources entry
//     `{plugin: FILE, set: {NAME.KEY: VALUE}}`.
// Both are in capbench/planners/types.hpp. A plugin declares its settings as every
// capbench config does (capbench/worlds/settings.hpp), so that `--set NAME.KEY=VALUE`, the
// ranges' validation, the resolved config in summary.json and `capbench config list
// --planner-plugin FILE` (or --global-plugin FILE) work for it as for a built-in one:
//
//   struct MyConfig {
//     double v_max = 0.6;
//     void fields(capbench::settings::Visitor& v) {
//       v.number("v_max", v_max, capbench::settings::above("m/s", 0, 5, "top speed"));
//     }
//     void validate() const {}  // optional: rules across fields, throw InputError("", KEY, RULE)
//   };
//   std::unique_ptr<capbench::LocalPlanner> make_mine(const MyConfig& c, const capbench::RobotSpec& r);
//   CAPBENCH_PLANNER_PLUGIN("mine", "what it does, in one line", MyConfig, make_mine)
//
//   // A global path source: the factory also gets the episode's global seed.
//   std::unique_ptr<capbench::GlobalPathSource> make_route(const RouteConfig& c, const capbench::RobotSpec& r,
//                                                          std::uint64_t seed);
//   CAPBENCH_GLOBAL_PATH_PLUGIN("route", "what it does, in one line", RouteConfig, make_route)
//
// Each macro defines the one symbol capbench looks up for its kind,
// capbench_planner_plugin_v1 or capbench_global_path_plugin_v1, an extern "C" function
// returning the descriptor below; a shared object may define either or both (with two
// different names). A name is [a-z0-9_]+ and must be no built-in planner's or source's,
// no settings group's (episode, sim, mpc, ...) and no other loaded plugin's.
//
// A plugin links no capbench library (CMake: target_link_libraries(mine PRIVATE
// capbench::plugin)): the capbench binary or Python module that loads it exports what
// the headers declare. It is refused, with one line and exit code 2, when its
// descriptor's ABI version is not the loader's: C++ types cross the boundary, so the
// plugin must be compiled against the headers of the capbench that loads it, with the
// same compiler family and standard library. What the plugin's code throws, returns
// broken (NaN, an empty path) or never returns from becomes the status of the episode,
// as for a built-in planner or source.
#include <cstdint>
#include <memory>

#include "capbench/planners/types.hpp"
#include "capbench/version.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

// Changes with every change of a type a plugin sees (LocalPlanner, GlobalPathSource,
// PlanningProblem, RobotSpec, settings::Visitor, the descriptors): a plugin built against
// other headers is refused rather than crashing. One version for both kinds.
inline constexpr int kPluginAbiVersion = CAPBENCH_PLANNER_PLUGIN_ABI;
inline constexpr int kPlannerPluginAbiVersion = kPluginAbiVersion;
inline constexpr const char* kPlannerPluginSymbol = "capbench_planner_plugin_v1";
inline constexpr const char* kGlobalPathPluginSymbol = "capbench_global_path_plugin_v1";

// One configuration of a plugin: its settings at their defaults when made, then set,
// validated and recorded by capbench.
class PluginConfig {
 public:
  virtual ~PluginConfig() = default;
  virtual void fields(settings::Visitor& v) = 0;
  // Rules beyond each field's range; throws InputError("", KEY, RULE) (KEY without prefix).
  virtual void validate() const = 0;
};

// A planner plugin's configuration, asked for a planner per episode.
class PlannerPluginConfig : public PluginConfig {
 public:
  virtual std::unique_ptr<LocalPlanner> make_planner(const RobotSpec& robot) const = 0;
};

// A global-path plugin's configuration, asked for a source per global plan; `seed` is the
// episode's global seed (the same seed, the same path).
class GlobalPathPluginConfig : public PluginConfig {
 public:
  virtual std::unique_ptr<GlobalPathSource> make_source(const RobotSpec& robot, std::uint64_t seed) const = 0;
};

template <class Config>
struct PluginDescriptor {
  int abi_version = 0;                 // kPluginAbiVersion of the headers it was built with
  const char* name = nullptr;          // the plugin's name, the prefix of its settings: [a-z0-9_]+
  const char* description = nullptr;   // one line
  const char* capbench_version = nullptr;  // CAPBENCH_VERSION_STRING it was built with (information)
  std::unique_ptr<Config> (*make_config)() = nullptr;
};
using PlannerPluginDescriptor = PluginDescriptor<PlannerPluginConfig>;
using GlobalPathPluginDescriptor = PluginDescriptor<GlobalPathPluginConfig>;

// The settings part of a plugin configuration made from a struct Config with
// fields(Visitor&) and, optionally, validate() const.
template <class Base, class Config>
class PluginConfigOf : public Base {
 public:
  void fields(settings::Visitor& v) override { config_.fields(v); }
  void validate() const override {
    if constexpr (requires(const Config& c) { c.validate(); }) config_.validate();
  }

 protected:
  Config config_;
};

// Make(const Config&, const RobotSpec&) returns the planner.
template <class Config, auto Make>
class PlannerPluginConfigOf final : public PluginConfigOf<PlannerPluginConfig, Config> {
 public:
  std::unique_ptr<LocalPlanner> make_planner(const RobotSpec& robot) const override {
    return Make(this->config_, robot);
  }
};

// Make(const Config&, const RobotSpec&, std::uint64_t seed) returns the source.
template <class Config, auto Make>
class GlobalPathPluginConfigOf final : public PluginConfigOf<GlobalPathPluginConfig, Config> {
 public:
  std::unique_ptr<GlobalPathSource> make_source(const RobotSpec& robot, std::uint64_t seed) const override {
    return Make(this->config_, robot, seed);
  }
};

}  // namespace capbench

// The entry point of one kind (KIND: Planner or GlobalPath): SYMBOL returns a static
// descriptor. NAME and DESCRIPTION: string literals; CONFIG: the settings struct; MAKE: the factory.
#define CAPBENCH_PLUGIN_ENTRY_(SYMBOL, KIND, NAME, DESCRIPTION, CONFIG, MAKE)                              \
  extern "C" __attribute__((visibility("default"))) const ::capbench::KIND##PluginDescriptor* SYMBOL() {   \
    static const ::capbench::KIND##PluginDescriptor descriptor{                                           \
        ::capbench::kPluginAbiVersion, NAME, DESCRIPTION, CAPBENCH_VERSION_STRING,                        \
        []() -> std::unique_ptr<::capbench::KIND##PluginConfig> {                                         \
          return std::make_unique<::capbench::KIND##PluginConfigOf<CONFIG, MAKE>>();                      \
        }};                                                                                               \
    return &descriptor;                                                                                   \
  }

#define CAPBENCH_PLANNER_PLUGIN(NAME, DESCRIPTION, CONFIG, MAKE) \
  CAPBENCH_PLUGIN_ENTRY_(capbench_planner_plugin_v1, Planner, NAME, DESCRIPTION, CONFIG, MAKE)
#define CAPBENCH_GLOBAL_PATH_PLUGIN(NAME, DESCRIPTION, CONFIG, MAKE) \
  CAPBENCH_PLUGIN_ENTRY_(capbench_global_path_plugin_v1, GlobalPath, NAME, DESCRIPTION, CONFIG, MAKE)
