#pragma once
// Analytic test terrains built straight from a formula (no generator involved).
#include <cmath>
#include <functional>

#include "capbench/worlds/heightfield.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench::testing {

inline Heightfield sampled(double x0, double y0, double sx, double sy, double res,
                           const std::function<double(double, double)>& f) {
  GridGeometry g;
  g.origin_x = x0;
  g.origin_y = y0;
  g.resolution = res;
  g.nx = static_cast<int>(std::lround(sx / res)) + 1;
  g.ny = static_cast<int>(std::lround(sy / res)) + 1;
  std::vector<double> h;
  h.reserve(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h.push_back(f(g.x_of(i), g.y_of(j)));
  return Heightfield(g, std::move(h), "<test>");
}

// z = tan(slope) * (cos(dir) x + sin(dir) y): uphill towards yaw `dir`.
inline TerrainMap plane_map(double slope_rad, double dir, double x0, double y0, double sx, double sy,
                            double res = 0.1) {
  const double t = std::tan(slope_rad);
  return TerrainMap(sampled(x0, y0, sx, sy, res, [&](double x, double y) {
    return t * (std::cos(dir) * x + std::sin(dir) * y);
  }));
}

}  // namespace capbench::testing
