#pragma once
// Analytic terrain for the global-path tests.
#include <cmath>
#include <functional>
#include <string>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/robot.hpp"
#include "capbench/worlds/terrain_map.hpp"
#include "capbench/worlds/world.hpp"

namespace capbench::testing {

inline TerrainMap make_map(double size, double res, const std::function<double(double, double)>& z) {
  GridGeometry g;
  g.resolution = res;
  g.nx = static_cast<int>(std::lround(size / res)) + 1;
  g.ny = g.nx;
  std::vector<double> h(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = z(g.x_of(i), g.y_of(j));
  return TerrainMap(Heightfield(g, std::move(h)));
}

inline std::string world_path(const std::string& name) { return std::string(CAPBENCH_SOURCE_DIR) + "/worlds/" + name; }

struct LoadedWorld {
  World world;
  RobotSpec robot;
  TerrainMap map;
  explicit LoadedWorld(const std::string& file)
      : world(load_world(world_path(file))), robot(load_robot(world.robot_file)), map(world.mapped_heights()) {}
};

// A mesa: flat top of `height` [m] within `r_top` of (cx, cy), sides falling at
// `side_deg` to the plain at 0.
inline double mesa(double x, double y, double cx, double cy, double r_top, double height, double side_deg) {
  const double r = std::hypot(x - cx, y - cy);
  const double drop = (r - r_top) * std::tan(side_deg * M_PI / 180.0);
  return std::clamp(height - std::max(0.0, drop), 0.0, height);
}

}  // namespace capbench::testing
