// capbench world info|import|export
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "capbench/experiments/cli.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench {

namespace {

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * (v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double round_to(double v, double q) {
  const double inv = std::round(1.0 / q);
  return std::round(v * inv) / inv;
}

nlohmann::ordered_json world_info(const World& w) {
  const auto& g = w.ground.geometry();
  std::vector<double> slopes;
  slopes.reserve(w.ground.data().size());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) slopes.push_back(std::atan(w.ground.sample_gradient(i, j).norm()) * 180.0 / M_PI);
  const double smax = *std::max_element(slopes.begin(), slopes.end());
  const double p95 = percentile(slopes, 0.95);
  const double p50 = percentile(slopes, 0.50);

  nlohmann::ordered_json j;
  j["name"] = w.name;
  j["file"] = w.file;
  j["size_m"] = {round_to(g.size_x(), 1e-6), round_to(g.size_y(), 1e-6)};
  j["bounds"] = {g.origin_x, g.origin_y, round_to(g.x_max(), 1e-6), round_to(g.y_max(), 1e-6)};
  j["resolution_m"] = g.resolution;
  j["samples"] = {g.nx, g.ny};
  j["z_min"] = round_to(w.ground.z_min(), 1e-4);
  j["z_max"] = round_to(w.ground.z_max(), 1e-4);
  j["slope_deg"] = {{"p50", round_to(p50, 0.01)}, {"p95", round_to(p95, 0.01)}, {"max", round_to(smax, 0.01)}};
  j["obstacles"] = w.trees.size();
  nlohmann::ordered_json tasks = nlohmann::ordered_json::array();
  for (const auto& t : w.tasks) {
    const double len = std::hypot(t.goal_x - t.start.x, t.goal_y - t.start.y);
    tasks.push_back({{"name", t.name},
                     {"start", {t.start.x, t.start.y, t.start.yaw}},
                     {"goal", {t.goal_x, t.goal_y}},
                     {"straight_line_m", round_to(len, 0.001)}});
  }
  j["tasks"] = tasks;
  j["robot"] = w.robot_file;
  return j;
}

}  // namespace

void add_world_commands(CLI::App& app) {
  CLI::App* world = app.add_subcommand("world", "Inspect, import and export worlds");
  world->require_subcommand(1);

  auto info_file = std::make_shared<std::string>();
  CLI::App* info = world->add_subcommand("info", "Print a world's summary as one JSON object");
  info->add_option("WORLD", *info_file, "World YAML file")->required();
  info->callback([info_file] {
    const World w = load_world(*info_file);
    std::cout << world_info(w).dump(2) << "\n";
  });
}

}  // namespace capbench
