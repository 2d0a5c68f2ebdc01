#include "capbench/worlds/route_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>

namespace capbench {

RouteChecker::RouteChecker(const TerrainMap& map, const RouteCheckConfig& cfg) : map_(map), cfg_(cfg) {
  const GridGeometry& g = map.geometry();
  obstacle_density_ = static_cast<double>(map.obstacle_count()) / (static_cast<double>(g.nx) * g.ny);

  // Map samples that no footprint may cover: too steep, or an obstacle (with its margin).
  const double limit = std::tan(cfg.max_slope_deg * M_PI / 180.0);
  std::vector<char> steep(static_cast<std::size_t>(g.nx) * g.ny, 0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      steep[static_cast<std::size_t>(j) * g.nx + i] = map.gradient(g.x_of(i), g.y_of(j)).norm() > limit;

  // The search grid over the map, cell centres inside it.
  cx_ = std::max(1, static_cast<int>(std::floor(g.size_x() / cfg.cell_m)));
  cy_ = std::max(1, static_cast<int>(std::floor(g.size_y() / cfg.cell_m)));
  const double r_foot = cfg.footprint_radius_m, r_obs = cfg.footprint_radius_m + cfg.clearance_m;
  const int w = static_cast<int>(std::ceil(r_obs / g.resolution));
  passable_.assign(static_cast<std::size_t>(cx_) * cy_, 0);
  int n_passable = 0;
  for (int b = 0; b < cy_; ++b)
    for (int a = 0; a < cx_; ++a) {
      const Eigen::Vector2d c = centre(a, b);
      // The whole footprint on the map.
      if (c.x() - r_foot < g.origin_x || c.y() - r_foot < g.origin_y || c.x() + r_foot > g.x_max() ||
          c.y() + r_foot > g.y_max())
        continue;
      const int i0 = g.nearest_i(c.x());
      const int j0 = g.nearest_j(c.y());
      bool ok = true;
      for (int j = std::max(0, j0 - w); ok && j <= std::min(g.ny - 1, j0 + w); ++j)
        for (int i = std::max(0, i0 - w); ok && i <= std::min(g.nx - 1, i0 + w); ++i) {
          const double d = std::hypot(g.x_of(i) - c.x(), g.y_of(j) - c.y());
          if (d <= r_obs && map.obstacle_cell(i, j)) ok = false;
          else if (d <= r_foot && steep[static_cast<std::size_t>(j) * g.nx + i]) ok = false;
        }
      if (ok) {
        passable_[static_cast<std::size_t>(b) * cx_ + a] = 1;
        ++n_passable;
      }
    }
  passable_fraction_ = static_cast<double>(n_passable) / (static_cast<double>(cx_) * cy_);
}

Eigen::Vector2d RouteChecker::centre(int a, int b) const {
  const GridGeometry& g = map_.geometry();
  return Eigen::Vector2d(g.origin_x + (a + 0.5) * cfg_.cell_m, g.origin_y + (b + 0.5) * cfg_.cell_m);
}

bool RouteChecker::cell_of(const Eigen::Vector2d& p, int* a, int* b) const {
  const GridGeometry& g = map_.geometry();
  *a = static_cast<int>(std::floor((p.x() - g.origin_x) / cfg_.cell_m));
  *b = static_cast<int>(std::floor((p.y() - g.origin_y) / cfg_.cell_m));
  return *a >= 0 && *b >= 0 && *a < cx_ && *b < cy_ && passable_[static_cast<std::size_t>(*b) * cx_ + *a];
}

bool RouteChecker::passable(const Eigen::Vector2d& p) const {
  int a, b;
  return cell_of(p, &a, &b);
}

RouteCheck RouteChecker::check(const Eigen::Vector2d& start, const Eigen::Vector2d& goal) const {
  RouteCheck out;
  out.straight_m = (goal - start).norm();
  out.obstacle_density = obstacle_density_;
  out.passable_fraction = passable_fraction_;
  {
    const double res = map_.geometry().resolution;
    const int n = std::max(2, static_cast<int>(std::ceil(out.straight_m / (0.5 * res))) + 1);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = start + (goal - start) * (static_cast<double>(k) / (n - 1));
      if (map_.contains(p.x(), p.y()))
        out.straight_max_slope_deg = std::max(out.straight_max_slope_deg, map_.slope_rad(p.x(), p.y()) * 180.0 / M_PI);
    }
  }
  const int cx = cx_, cy = cy_;
  const std::vector<char>& passable = passable_;
  int sa, sb, ga, gb;
  if (!cell_of(start, &sa, &sb)) {
    out.why = "the start's cell is not passable (slope, obstacle or map edge under the footprint)";
    return out;
  }
  if (!cell_of(goal, &ga, &gb)) {
    out.why = "the goal's cell is not passable (slope, obstacle or map edge under the footprint)";
    return out;
  }

  // Dijkstra, 8-connected; ties broken by cell index, so the route repeats bitwise.
  const std::size_t n = static_cast<std::size_t>(cx) * cy;
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> parent(n, -1);
  using Item = std::tuple<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const std::size_t s = static_cast<std::size_t>(sb) * cx + sa, t = static_cast<std::size_t>(gb) * cx + ga;
  dist[s] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u]) continue;
    if (u == t) break;
    const int ua = static_cast<int>(u % cx), ub = static_cast<int>(u / cx);
    for (int db = -1; db <= 1; ++db)
      for (int da = -1; da <= 1; ++da) {
        if (!da && !db) continue;
        const int va = ua + da, vb = ub + db;
        if (va < 0 || vb < 0 || va >= cx || vb >= cy) continue;
        const std::size_t v = static_cast<std::size_t>(vb) * cx + va;
        if (!passable[v]) continue;
        // A diagonal step needs both side cells too, so no corner is cut.
        if (da && db && (!passable[static_cast<std::size_t>(ub) * cx + va] || !passable[static_cast<std::size_t>(vb) * cx + ua]))
          continue;
        const double nd = d + cfg_.cell_m * (da && db ? std::sqrt(2.0) : 1.0);
        if (nd < dist[v]) {
          dist[v] = nd;
          parent[v] = static_cast<std::int64_t>(u);
          open.push({nd, v});
        }
      }
  }
  if (!std::isfinite(dist[t])) {
    out.why = "no passable route between the start's and the goal's cells";
    return out;
  }
  std::vector<Eigen::Vector2d> cells;
  for (std::int64_t v = static_cast<std::int64_t>(t); v >= 0; v = parent[static_cast<std::size_t>(v)])
    cells.push_back(centre(static_cast<int>(v % cx), static_cast<int>(v / cx)));
  std::reverse(cells.begin(), cells.end());
  out.route.push_back(start);
  for (const auto& c : cells) out.route.push_back(c);
  out.route.push_back(goal);
  for (std::size_t k = 1; k < out.route.size(); ++k) out.length_m += (out.route[k] - out.route[k - 1]).norm();
  out.detour_ratio = out.straight_m > 0.0 ? out.length_m / out.straight_m : 1.0;
  out.found = true;
  return out;
}

RouteCheck check_route(const TerrainMap& map, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                       const RouteCheckConfig& cfg) {
  return RouteChecker(map, cfg).check(start, goal);
}

}  // namespace capbench
