// capbench config list [GROUP] [--format text|json|md]: every declared setting with its
// type, unit, default, range and description, generated from the declarations
// (settings.hpp), so that the listing and the README's tables cannot drift from the code.
#include <iostream>
#include <memory>
#include <sstream>

#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/baselines/putn_planner.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/baselines/uneven_planner.hpp"
#include "capbench/experiments/cli.hpp"
#include "capbench/experiments/episode.hpp"
#include "capbench/experiments/experiment.hpp"
#include "capbench/experiments/planner_factory.hpp"
#include "capbench/planners/cap_planner.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/settings.hpp"

namespace capbench {

namespace {

struct Group {
  std::string name, where;  // where the keys are written
  std::vector<settings::Row> rows;
};

std::vector<settings::Row> rows_with_prefix(const std::vector<settings::Row>& all, const std::string& prefix) {
  std::vector<settings::Row> out;
  for (const auto& r : all)
    if (r.key.rfind(prefix, 0) == 0) out.push_back(r);
  return out;
}

std::vector<Group> groups() {
  EpisodeConfig episode;
  RobotSpec robot;
  ExperimentVariation variation;
  CapConfig cap;
  TebPlannerConfig teb;
  PutnConfig putn;
  UnevenConfig uneven;
  HybridAStarConfig hybrid_astar;
  PfRrtConfig pf_rrt;
  GroundContact ground;
  const auto all = settings::rows(settings::of(episode), "");
  const std::string set = "keys of an experiment's `settings` and of `--set`";
  const auto planner = [](const std::string& name) {
    return "keys of a planner's `set` in an experiment and of `--set " + name + ".KEY=VALUE`";
  };
  const auto global = [](const std::string& name) {
    return "keys of the `set` of a global source `" + name + "` in an experiment and of `capbench path --param`";
  };
  return {{"episode", set, rows_with_prefix(all, "episode.")},
          {"sim", set, rows_with_prefix(all, "sim.")},
          {"mpc", set, rows_with_prefix(all, "mpc.")},
          {"ground", "keys of a world file's `ground`, of an experiment's `settings` and of `--set`",
           settings::rows(settings::of(ground), "ground.")},
          {"variation", "keys of an experiment's `variation`", settings::rows(settings::of(variation), "variation.")},
          {"robot", "keys of a robot file, worlds/robots/*.yaml", settings::rows(settings::of(robot), "")},
          {"cap", planner("cap"), settings::rows(settings::of(cap), "cap.")},
          {"teb", planner("teb"), settings::rows(settings::of(teb), "teb.")},
          {"putn", planner("putn"), settings::rows(settings::of(putn), "putn.")},
          {"uneven", planner("uneven"), settings::rows(settings::of(uneven), "uneven.")},
          {"hybrid_astar", global("hybrid_astar"), settings::rows(settings::of(hybrid_astar), "")},
          {"pf_rrt", global("pf_rrt"), settings::rows(settings::of(pf_rrt), "")}};
}

std::string value_text(const nlohmann::ordered_json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

void print_text(const std::vector<Group>& gs) {
  for (const auto& g : gs) {
    std::cout << g.name << " (" << g.where << ")\n";
    for (const auto& r : g.rows)
      std::cout << "  " << r.key << "  " << r.type << "  default " << value_text(r.default_value)
                << (r.range.empty() ? "" : "  " + r.range) << "  " << r.doc << "\n";
  }
}

// A cell of a markdown table: '|' would end it.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void print_md(const std::vector<Group>& gs) {
  for (const auto& g : gs) {
    std::cout << "**" << g.name << "** (" << g.where << ")\n\n";
    std::cout << "| key | type | default | range | description |\n|---|---|---|---|---|\n";
    for (const auto& r : g.rows)
      std::cout << "| `" << r.key << "` | " << r.type << " | " << cell(value_text(r.default_value)) << " | "
                << cell(r.range) << " | " << cell(r.doc) << " |\n";
    std::cout << "\n";
  }
}

void print_json(const std::vector<Group>& gs) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& g : gs)
    for (const auto& r : g.rows)
      out.push_back({{"group", g.name},
                     {"key", r.key},
                     {"type", r.type},
                     {"unit", r.unit},
                     {"default", r.default_value},
                     {"range", r.range},
                     {"description", r.doc}});
  std::cout << out.dump(2) << "\n";
}

struct ListArgs {
  std::string group, format = "text";
  std::vector<std::string> plugins;         // planner plugins whose settings are listed too
  std::vector<std::string> global_plugins;  // global-path plugins whose settings are listed too
};

// The listing group of a plugin's settings.
Group plugin_group(const PluginInfo& p) {
  const std::string where = p.kind == PluginKind::kPlanner ? "a planner plugin's `set` in an experiment"
                                                           : "a global-path plugin's `set` in an experiment";
  return {p.name, "keys of " + where + " and of `--set " + p.name + ".KEY=VALUE` (" + p.file + ")", plugin_rows(p)};
}

void list_command(const ListArgs& a) {
  std::vector<Group> gs = groups();
  for (const auto& file : a.plugins) gs.push_back(plugin_group(load_plugin(file, PluginKind::kPlanner, "--planner-plugin")));
  for (const auto& file : a.global_plugins)
    gs.push_back(plugin_group(load_plugin(file, PluginKind::kGlobalPath, "--global-plugin")));
  if (!a.group.empty()) {
    std::vector<Group> one;
    std::string known;
    for (const auto& g : gs) {
      if (g.name == a.group) one.push_back(g);
      known += (known.empty() ? "" : ", ") + g.name;
    }
    if (one.empty())
      throw InputError("<cli>", "GROUP", "unknown group '" + excerpt(a.group) + "' (known: " + known + ")");
    gs = one;
  }
  if (a.format == "text") print_text(gs);
  else if (a.format == "md") print_md(gs);
  else if (a.format == "json") print_json(gs);
  else throw InputError("<cli>", "--format", "'" + excerpt(a.format) + "': expected text, md or json");
}

}  // namespace

void add_config_command(CLI::App& app) {
  CLI::App* config = app.add_subcommand("config", "The declared settings");
  config->require_subcommand(1);
  auto a = std::make_shared<ListArgs>();
  CLI::App* list = config->add_subcommand("list", "Every setting: key, type, default, range, description");
  list->add_option("GROUP", a->group,
                   "episode, sim, mpc, ground, variation, robot, cap, teb, putn, uneven, hybrid_astar or pf_rrt (default: all)");
  list->add_option("--format", a->format, "text, md or json")->capture_default_str();
  list->add_option("--planner-plugin", a->plugins, "A planner plugin's shared object: its settings too (repeatable)");
  list->add_option("--global-plugin", a->global_plugins,
                   "A global-path plugin's shared object: its settings too (repeatable)");
  list->callback([a] { list_command(*a); });
}

}  // namespace capbench
