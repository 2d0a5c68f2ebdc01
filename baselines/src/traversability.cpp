#include "capbench/baselines/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "capbench/baselines/plane_fit.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

const std::vector<std::pair<WindowRounding, std::string>>& window_rounding_names() {
  static const std::vector<std::pair<WindowRounding, std::string>> names = {{WindowRounding::kTruncate, "truncate"},
                                                                            {WindowRounding::kRound, "round"}};
  return names;
}

const std::vector<std::pair<SpreadTest, std::string>>& spread_test_names() {
  static const std::vector<std::pair<SpreadTest, std::string>> names = {{SpreadTest::kPutn, "putn"},
                                                                        {SpreadTest::kNone, "none"}};
  return names;
}

void TraversabilityConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.number("fit_radius_m", fit_radius_m, above("m", 0, inf, "half-width of the plane-fit window"));
  settings::enumeration(v, "window_rounding", window_rounding, window_rounding_names(),
                        settings::described("window cells per side: truncate = PUTN's int(radius / float "
                                            "resolution), round = the nearest count"));
  v.number("vertical_band_m", vertical_band_m,
           above("m", 0, inf, "points within this height of the centre sample take part in the fit"));
  v.number("w_total", w_total, closed("", 0, inf, "overall weight of tau (PUTN's w_fit_plane)"));
  v.number("w_flatness", w_flatness, closed("1/m^4", 0, inf, "weight of the flatness indicator"));
  v.number("w_slope_per_deg", w_slope_per_deg, closed("1/deg", 0, inf, "weight of the slope indicator"));
  v.number("w_sparsity", w_sparsity, closed("", 0, inf, "weight of the sparsity indicator"));
  settings::Spec ratio_min_spec = closed("", 0, 1, "empty-column ratio where sparsity starts");
  ratio_min_spec.hi_open = true;
  v.number("ratio_min", ratio_min, ratio_min_spec);
  v.number("ratio_max", ratio_max, above("", 0, 1, "empty-column ratio where sparsity is 1 (> ratio_min)"));
  settings::enumeration(v, "spread_test", spread_test, spread_test_names(),
                        settings::described("the sparsity ramp needs PUTN's conv_thre test (putn) or not (none)"));
  v.number("conv_threshold", conv_threshold,
           closed("1/cells^4", 0, inf, "PUTN's conv_thre: the ramp applies where 1 / spread exceeds it"));
}

void TraversabilityConfig::set(const std::string& key, const std::string& value) {
  if (!settings::set(settings::of(*this), key, value, "<cli>", "traversability."))
    settings::unknown_key(settings::of(*this), key, "<cli>", "traversability.");
}

void TraversabilityConfig::validate(const std::string& prefix) const {
  settings::validate(settings::of(*this), "<config>", prefix + ".");
  if (!(ratio_max > ratio_min)) {
    std::ostringstream s;
    s << "= " << ratio_max << ": must be > ratio_min (" << ratio_min << ")";
    throw InputError("<config>", prefix + ".ratio_max", s.str());
  }
}

int traversability_window_cells(const TraversabilityConfig& cfg, double resolution_m) {
  // PUTN: static_cast<int>(double radius / float resolution).
  const double n = cfg.window_rounding == WindowRounding::kTruncate
                       ? std::floor(cfg.fit_radius_m / static_cast<double>(static_cast<float>(resolution_m)))
                       : std::round(cfg.fit_radius_m / resolution_m);
  return std::max(1, static_cast<int>(n));
}

Traversability putn_traversability(const TerrainMap& map, double x, double y, const TraversabilityConfig& cfg) {
  Traversability t;
  if (!map.contains(x, y)) return t;
  const auto& g = map.geometry();
  const auto& hf = map.heightfield();
  const int ci = std::clamp(g.nearest_i(x), 0, g.nx - 1), cj = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  const double zc = hf.at(ci, cj);
  const int n = traversability_window_cells(cfg, g.resolution);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>((2 * n + 1) * (2 * n + 1)));
  int columns = 0, empty = 0;
  // The spread test's terms: the first empty column in PUTN's loop order (x index outer,
  // y index inner) and the sum over all of them. (The points are collected y outer, as
  // before, so that with spread_test = none the fit is the same to the last bit.)
  int first_di = n + 1, first_dj = n + 1;
  double sum_d2 = 0.0;
  for (int dj = -n; dj <= n; ++dj) {
    for (int di = -n; di <= n; ++di) {
      const int i = ci + di, j = cj + dj;
      ++columns;
      // Beyond the map edge there is no ground: PUTN sees an empty column there too.
      const bool off = i < 0 || j < 0 || i >= g.nx || j >= g.ny;
      if (off || map.obstacle_cell(i, j) || std::abs(hf.at(i, j) - zc) > cfg.vertical_band_m) {
        ++empty;
        if (di < first_di || (di == first_di && dj < first_dj)) first_di = di, first_dj = dj;
        const double d = static_cast<double>(di - dj);
        sum_d2 += d * d;
        continue;
      }
      pts.emplace_back(g.x_of(i), g.y_of(j), hf.at(i, j));
    }
  }
  const double d0 = empty > 0 ? static_cast<double>(first_di - first_dj) : 0.0;
  t.points = pts.size();
  t.columns = static_cast<std::size_t>(columns);
  t.empty_columns = static_cast<std::size_t>(empty);
  t.spread = d0 * d0 * sum_d2 / 16.0;
  const PlaneFit f = fit_plane_svd(pts);
  if (!f.ok) return t;
  t.fitted = true;
  t.normal = f.normal;
  double flat = 0.0;
  for (const auto& p : pts) {
    const double r = f.normal.dot(p - f.centroid);
    flat += (r * r) * (r * r);
  }
  t.flatness = flat / (1.0 + static_cast<double>(pts.size()));
  t.slope_deg = f.slope_rad * 180.0 / M_PI;
  const double ratio = static_cast<double>(empty) / static_cast<double>(columns);
  const double ramp = (ratio - cfg.ratio_min) / (cfg.ratio_max - cfg.ratio_min);
  if (cfg.spread_test == SpreadTest::kPutn) {
    // PUTN's strict bounds; 1 / 0 is +inf, which passes.
    const bool spread_ok = t.spread == 0.0 || 1.0 / t.spread > cfg.conv_threshold;
    if (empty > 0 && ratio > cfg.ratio_max) t.sparsity = 1.0;
    else if (empty > 0 && ratio > cfg.ratio_min && ratio < cfg.ratio_max && spread_ok) t.sparsity = ramp;
    else t.sparsity = 0.0;
  } else {
    if (ratio > cfg.ratio_max) t.sparsity = 1.0;
    else if (ratio > cfg.ratio_min) t.sparsity = ramp;
    else t.sparsity = 0.0;
  }
  const double tau =
      cfg.w_total * (cfg.w_flatness * t.flatness + cfg.w_slope_per_deg * t.slope_deg + cfg.w_sparsity * t.sparsity);
  t.tau = std::clamp(tau, 0.0, 1.0);
  return t;
}

}  // namespace capbench
