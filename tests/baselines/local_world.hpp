#pragma once
// Test terrains for the local baselines: flat or tilted ground with trees burnt in as
// tall samples (as World::mapped_heights does), and a feasibility check of a
// trajectory against the trees.
#include <algorithm>
#include <cmath>
#include <vector>

#include "capbench/planners/types.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench::testing {

struct TestTree {
  double x, y, r;
};

inline TerrainMap forest_map(double x0, double y0, double size, const std::vector<TestTree>& trees, double slope = 0.0) {
  GridGeometry g;
  g.origin_x = x0;
  g.origin_y = y0;
  g.resolution = 0.1;
  g.nx = g.ny = static_cast<int>(std::lround(size / 0.1)) + 1;
  std::vector<double> h;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.x_of(i), y = g.y_of(j);
      double z = std::tan(slope) * x;
      for (const auto& t : trees)
        if (std::hypot(x - t.x, y - t.y) <= t.r) z += 5.0;
      h.push_back(z);
    }
  }
  return TerrainMap(Heightfield(g, std::move(h), "<test>"));
}

// Smallest clearance [m] along the trajectory's polyline, sampled every 2 cm.
inline double min_clearance(const TerrainMap& map, const TimedTrajectory& t) {
  double best = map.clearance(t.poses.front().x, t.poses.front().y);
  for (std::size_t k = 0; k + 1 < t.poses.size(); ++k) {
    const double dx = t.poses[k + 1].x - t.poses[k].x, dy = t.poses[k + 1].y - t.poses[k].y;
    const int m = std::max(1, static_cast<int>(std::ceil(std::hypot(dx, dy) / 0.02)));
    for (int i = 1; i <= m; ++i) {
      const double f = static_cast<double>(i) / m;
      best = std::min(best, map.clearance(t.poses[k].x + f * dx, t.poses[k].y + f * dy));
    }
  }
  return best;
}

// Largest |v| and |omega| over the segments.
inline void max_rates(const TimedTrajectory& t, double* v, double* w) {
  *v = *w = 0.0;
  for (std::size_t k = 0; k + 1 < t.poses.size(); ++k) {
    const double ds = std::hypot(t.poses[k + 1].x - t.poses[k].x, t.poses[k + 1].y - t.poses[k].y);
    *v = std::max(*v, ds / t.dt[k]);
    *w = std::max(*w, std::abs(wrap_angle(t.poses[k + 1].yaw - t.poses[k].yaw)) / t.dt[k]);
  }
}

// Scattered trees off a straight line y = 0 from x = 0 to 6, two of them on it.
inline std::vector<TestTree> scattered_trees() {
  return {{2.0, 0.1, 0.2}, {4.2, -0.3, 0.2}, {1.0, 2.0, 0.2}, {3.5, 2.2, 0.2}, {5.0, -2.5, 0.2}, {2.5, -2.0, 0.2}};
}

}  // namespace capbench::testing
