#include "capbench/baselines/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "capbench/baselines/plane_fit.hpp"
#include "param_util.hpp"

namespace capbench {

void TraversabilityConfig::set(const std::string& key, const std::string& value) {
  const double v = param::to_double(key, value);
  if (key == "fit_radius_m") fit_radius_m = v;
  else if (key == "vertical_band_m") vertical_band_m = v;
  else if (key == "w_total") w_total = v;
  else if (key == "w_flatness") w_flatness = v;
  else if (key == "w_slope_per_deg") w_slope_per_deg = v;
  else if (key == "w_sparsity") w_sparsity = v;
  else if (key == "ratio_min") ratio_min = v;
  else if (key == "ratio_max") ratio_max = v;
  else
    param::unknown("traversability", key,
                   "fit_radius_m, vertical_band_m, w_total, w_flatness, w_slope_per_deg, w_sparsity, ratio_min, ratio_max");
}

void TraversabilityConfig::validate(const std::string& prefix) const {
  const std::string p = prefix + ".";
  param::require(fit_radius_m > 0, p + "fit_radius_m", fit_radius_m, "must be > 0");
  param::require(vertical_band_m > 0, p + "vertical_band_m", vertical_band_m, "must be > 0");
  param::require(w_total >= 0, p + "w_total", w_total, "must be >= 0");
  param::require(w_flatness >= 0, p + "w_flatness", w_flatness, "must be >= 0");
  param::require(w_slope_per_deg >= 0, p + "w_slope_per_deg", w_slope_per_deg, "must be >= 0");
  param::require(w_sparsity >= 0, p + "w_sparsity", w_sparsity, "must be >= 0");
  param::require(ratio_min >= 0 && ratio_min < 1, p + "ratio_min", ratio_min, "must be in [0, 1)");
  param::require(ratio_max > ratio_min && ratio_max <= 1, p + "ratio_max", ratio_max,
                 "must be in (ratio_min, 1]");
}

Traversability putn_traversability(const TerrainMap& map, double x, double y, const TraversabilityConfig& cfg) {
  Traversability t;
  if (!map.contains(x, y)) return t;
  const auto& g = map.geometry();
  const auto& hf = map.heightfield();
  const int ci = std::clamp(g.nearest_i(x), 0, g.nx - 1), cj = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  const double zc = hf.at(ci, cj);
  const int n = std::max(1, static_cast<int>(std::lround(cfg.fit_radius_m / g.resolution)));
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>((2 * n + 1) * (2 * n + 1)));
  int columns = 0, empty = 0;
  for (int dj = -n; dj <= n; ++dj) {
    for (int di = -n; di <= n; ++di) {
      const int i = ci + di, j = cj + dj;
      ++columns;
      // Beyond the map edge there is no ground: PUTN sees an empty column there too.
      if (i < 0 || j < 0 || i >= g.nx || j >= g.ny || map.obstacle_cell(i, j)) {
        ++empty;
        continue;
      }
      const double z = hf.at(i, j);
      if (std::abs(z - zc) > cfg.vertical_band_m) {
        ++empty;
        continue;
      }
      pts.emplace_back(g.x_of(i), g.y_of(j), z);
    }
  }
  t.points = pts.size();
  const PlaneFit f = fit_plane_svd(pts);
  if (!f.ok) return t;
  double flat = 0.0;
  for (const auto& p : pts) {
    const double r = f.normal.dot(p - f.centroid);
    flat += (r * r) * (r * r);
  }
  t.flatness = flat / (1.0 + static_cast<double>(pts.size()));
  t.slope_deg = f.slope_rad * 180.0 / M_PI;
  const double ratio = static_cast<double>(empty) / static_cast<double>(columns);
  if (ratio > cfg.ratio_max) t.sparsity = 1.0;
  else if (ratio > cfg.ratio_min) t.sparsity = (ratio - cfg.ratio_min) / (cfg.ratio_max - cfg.ratio_min);
  else t.sparsity = 0.0;
  const double tau =
      cfg.w_total * (cfg.w_flatness * t.flatness + cfg.w_slope_per_deg * t.slope_deg + cfg.w_sparsity * t.sparsity);
  t.tau = std::clamp(tau, 0.0, 1.0);
  return t;
}

}  // namespace capbench
