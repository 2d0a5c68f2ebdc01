#include "capbench/planners/homotopy.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <utility>

namespace capbench {

namespace {

using Point = std::array<double, 2>;

// teb_local_planner skips the exploration within xy_goal_tolerance (cfg 0.2 m) of the goal.
constexpr double kNearGoal = 0.2;
// Detour test (teb_config.h: length_start_orientation_vector 0.4 m,
// detours_orientation_tolerance pi/2, max_ratio_detours_duration_best_duration 3).
constexpr double kStartVector = 0.4;
constexpr double kDetourAngle = 1.5707963267948966;
constexpr double kDetourDuration = 3.0;
// A bound on the depth-first search's expansions (the original has none): a roadmap of
// forward edges can hold exponentially many paths, and classes repeat among them.
constexpr long kMaxExpansions = 20000;

double seg_dist2(const Point& a, const Point& b, double px, double py) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double l2 = dx * dx + dy * dy;
  double f = l2 > 0.0 ? ((px - a[0]) * dx + (py - a[1]) * dy) / l2 : 0.0;
  f = std::clamp(f, 0.0, 1.0);
  const double ex = a[0] + f * dx - px, ey = a[1] + f * dy - py;
  return ex * ex + ey * ey;
}

bool edge_clear(const Point& a, const Point& b, const std::vector<ObstacleCluster>& clusters, double clearance) {
  const double c2 = clearance * clearance;
  for (const ObstacleCluster& c : clusters) {
    const double reach = c.radius + clearance;
    if (seg_dist2(a, b, c.x, c.y) >= reach * reach) continue;
    for (const Point& p : c.cells)
      if (seg_dist2(a, b, p[0], p[1]) < c2) return false;
  }
  return true;
}

std::vector<Point> band_polyline(const Band& b) {
  std::vector<Point> out;
  out.reserve(b.size());
  for (const auto& p : b.poses) out.push_back({p[0], p[1]});
  return out;
}

// Direction [rad] of the vector from the first pose farther than kStartVector back to
// the start (as the original measures it); false for a band shorter than that.
bool start_direction(const Band& b, double* dir) {
  if (b.size() < 2) return false;
  for (const auto& p : b.poses) {
    const double dx = b.poses[0][0] - p[0], dy = b.poses[0][1] - p[1];
    if (std::hypot(dx, dy) > kStartVector) {
      *dir = std::atan2(dy, dx);
      return true;
    }
  }
  return false;
}

double band_duration(const Band& b) {
  double t = 0.0;
  for (double d : b.dt) t += d;
  return t;
}

}  // namespace

void HomotopyConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  v.integer("homotopy_classes", classes,
            closed("", 1, 100, "most bands in distinct homotopy classes optimised per plan (1: one band)"));
  v.integer("homotopy_samples", roadmap_samples, closed("", 0, 1000, "roadmap samples of the class exploration"));
  v.number("homotopy_area_width", area_width,
           above("m", 0, 100, "width of the sampling rectangle about the start-goal line"));
  v.number("homotopy_area_length_scale", area_length_scale,
           closed("", 0.5, 2, "length of the sampling rectangle over the start-goal distance"));
  v.number("homotopy_heading_threshold", heading_threshold,
           closed("", 0, 1, "a roadmap edge's cosine to the start-goal direction must exceed this"));
  v.number("homotopy_hysteresis", hysteresis,
           closed("", 0, 2, "cost factor of the previously selected band when selecting"));
  v.number("homotopy_prefer_path", prefer_path,
           closed("", 0, 1, "cost factor of the band in the global path's class when selecting"));
  v.flag("homotopy_delete_detours", delete_detours,
         settings::described("drop warm-started bands that start backwards or take 3 times the selected one's time"));
}

std::vector<ObstacleCluster> obstacle_clusters(const TerrainMap& map) {
  const GridGeometry& g = map.geometry();
  std::vector<ObstacleCluster> out;
  if (map.obstacle_count() == 0) return out;
  std::vector<char> seen(static_cast<std::size_t>(g.nx) * g.ny, 0);
  const auto at = [&](int i, int j) { return static_cast<std::size_t>(j) * g.nx + i; };
  std::deque<std::pair<int, int>> queue;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (seen[at(i, j)] || !map.obstacle_cell(i, j)) continue;
      ObstacleCluster c;
      seen[at(i, j)] = 1;
      queue.push_back({i, j});
      while (!queue.empty()) {
        const auto [ci, cj] = queue.front();
        queue.pop_front();
        c.cells.push_back({g.x_of(ci), g.y_of(cj)});
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int ni = ci + di, nj = cj + dj;
            if (ni < 0 || nj < 0 || ni >= g.nx || nj >= g.ny || seen[at(ni, nj)] || !map.obstacle_cell(ni, nj)) continue;
            seen[at(ni, nj)] = 1;
            queue.push_back({ni, nj});
          }
      }
      double sx = 0.0, sy = 0.0;
      for (const Point& p : c.cells) sx += p[0], sy += p[1];
      c.x = sx / static_cast<double>(c.cells.size());
      c.y = sy / static_cast<double>(c.cells.size());
      for (const Point& p : c.cells) c.radius = std::max(c.radius, std::hypot(p[0] - c.x, p[1] - c.y));
      out.push_back(std::move(c));
    }
  return out;
}

std::vector<double> winding_signature(const std::vector<Point>& polyline, const std::vector<ObstacleCluster>& clusters) {
  std::vector<double> w(clusters.size(), 0.0);
  for (std::size_t l = 0; l < clusters.size(); ++l) {
    const double ox = clusters[l].x, oy = clusters[l].y;
    for (std::size_t k = 0; k + 1 < polyline.size(); ++k) {
      const double ax = polyline[k][0] - ox, ay = polyline[k][1] - oy;
      const double bx = polyline[k + 1][0] - ox, by = polyline[k + 1][1] - oy;
      if ((ax == 0.0 && ay == 0.0) || (bx == 0.0 && by == 0.0)) continue;
      w[l] += std::atan2(ax * by - ay * bx, ax * bx + ay * by);
    }
  }
  return w;
}

bool same_class(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t l = 0; l < a.size(); ++l)
    if (!(std::abs(a[l] - b[l]) < 1.0)) return false;
  return true;
}

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

bool in_exploration_area(const HomotopyConfig& cfg, const Point& start, const Point& goal, double x, double y) {
  const double dx = goal[0] - start[0], dy = goal[1] - start[1];
  const double len = std::hypot(dx, dy);
  if (!(len > 0.0)) return false;
  const double ux = dx / len, uy = dy / len;
  const double px = x - start[0], py = y - start[1];
  const double s = px * ux + py * uy, t = -px * uy + py * ux;
  const double s0 = 0.5 * (1.0 - cfg.area_length_scale) * len;
  return s >= s0 && s <= s0 + cfg.area_length_scale * len && std::abs(t) <= 0.5 * cfg.area_width;
}

void explore_roadmap(const HomotopyConfig& cfg, const Point& start, const Point& goal,
                     const std::vector<ObstacleCluster>& clusters, double clearance, std::uint64_t seed,
                     const std::function<bool(const std::vector<Point>&)>& visit) {
  const double dx = goal[0] - start[0], dy = goal[1] - start[1];
  const double len = std::hypot(dx, dy);
  if (!(len > 0.0)) return;
  const double ux = dx / len, uy = dy / len, nx = -uy, ny = ux;
  const double s0 = 0.5 * (1.0 - cfg.area_length_scale) * len;
  // Vertices: 0 start, 1..n samples, n + 1 goal (the original's order).
  std::vector<Point> v{start};
  SplitMix64 rng(seed);
  for (int i = 0; i < cfg.roadmap_samples; ++i) {
    const double s = s0 + rng.uniform() * len * cfg.area_length_scale;
    const double t = rng.uniform() * cfg.area_width - 0.5 * cfg.area_width;
    v.push_back({start[0] + s * ux + t * nx, start[1] + s * uy + t * ny});
  }
  v.push_back(goal);
  const std::size_t n = v.size(), goal_vtx = n - 1;
  // Directed edges i -> j (i not the goal), in vertex order: forward and clear.
  std::vector<std::vector<std::size_t>> adj(n);
  for (std::size_t i = 0; i + 1 < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double ex = v[j][0] - v[i][0], ey = v[j][1] - v[i][1];
      const double el = std::hypot(ex, ey);
      if (!(el > 0.0) || (ex * ux + ey * uy) / el <= cfg.heading_threshold) continue;
      if (!edge_clear(v[i], v[j], clusters, clearance)) continue;
      adj[i].push_back(j);
    }
  // Depth first as the original: from the last vertex, the goal if adjacent (one path),
  // then every unvisited non-goal neighbour in turn.
  std::vector<std::size_t> visited{0};
  std::vector<char> on(n, 0);
  on[0] = 1;
  bool go = true;
  long expansions = 0;
  std::function<void()> dfs = [&]() {
    if (!go || ++expansions > kMaxExpansions) return;
    const std::size_t back = visited.back();
    for (std::size_t w : adj[back])
      if (w == goal_vtx) {
        std::vector<Point> inner;
        for (std::size_t k = 1; k < visited.size(); ++k) inner.push_back(v[visited[k]]);
        go = visit(inner);
        break;
      }
    for (std::size_t w : adj[back]) {
      if (!go) return;
      if (on[w] || w == goal_vtx) continue;
      visited.push_back(w);
      on[w] = 1;
      dfs();
      on[w] = 0;
      visited.pop_back();
    }
  };
  dfs();
}

HomotopyPlanner::HomotopyPlanner(const TebConfig& teb, const HomotopyConfig& cfg) : teb_(teb), cfg_(cfg) {
  cands_.push_back({TebCore(teb_), {}, 0.0});
}

void HomotopyPlanner::reset() {
  cands_.clear();
  cands_.push_back({TebCore(teb_), {}, 0.0});
  best_ = 0;
  plans_ = 0;
  have_goal_ = false;
  clusters_.clear();
}

bool HomotopyPlanner::is_new(const std::vector<double>& sig) const {
  for (const Candidate& c : cands_)
    if (same_class(c.sig, sig)) return false;
  return true;
}

TebSolveInfo HomotopyPlanner::plan_single(const PlanningProblem& pb, const Pose2& goal, bool goal_yaw_fixed,
                                          const std::vector<Pose2>& way, TebTermHook* hook) {
  if (best_ != 0) std::swap(cands_[0], cands_[best_]);
  cands_.resize(1, {TebCore(teb_), {}, 0.0});
  best_ = 0;
  Candidate& c = cands_[0];
  c.core.initialise(pb.state, goal, goal_yaw_fixed, way);
  const TebSolveInfo info = c.core.optimise(pb, goal_yaw_fixed, hook);
  c.cost = info.final_cost;
  c.sig = winding_signature(band_polyline(c.core.band()), clusters_);
  return info;
}

void HomotopyPlanner::drop_detours() {
  // cands_[0] is the previously selected band.
  const Band& best = cands_[0].core.band();
  double best_dir = 0.0;
  if (cands_.size() < 2 || best.size() < 2 || !start_direction(best, &best_dir)) return;
  const double best_t = std::max(band_duration(best), 1.0);
  std::vector<Candidate> kept;
  kept.push_back(std::move(cands_[0]));
  for (std::size_t i = 1; i < cands_.size(); ++i) {
    const Band& b = cands_[i].core.band();
    double dir = 0.0;
    if (!start_direction(b, &dir)) continue;
    if (std::abs(wrap_angle(dir - best_dir)) > kDetourAngle) continue;
    if (band_duration(b) / best_t > kDetourDuration) continue;
    kept.push_back(std::move(cands_[i]));
  }
  cands_ = std::move(kept);
}

TebSolveInfo HomotopyPlanner::plan(const PlanningProblem& pb, const Pose2& goal, bool goal_yaw_fixed,
                                   const std::vector<Pose2>& way, TebTermHook* hook) {
  const std::uint64_t seed = plans_++;
  clusters_ = obstacle_clusters(*pb.map);
  const Point start{pb.state.pose.x, pb.state.pose.y}, end{goal.x, goal.y};
  bool explore = cfg_.classes > 1 && std::hypot(end[0] - start[0], end[1] - start[1]) >= kNearGoal;
  if (explore) {
    explore = false;
    for (const ObstacleCluster& c : clusters_)
      if (in_exploration_area(cfg_, start, end, c.x, c.y)) explore = true;
  }
  const bool jumped = have_goal_ && std::hypot(goal.x - last_goal_x_, goal.y - last_goal_y_) > teb_.goal_jump;
  have_goal_ = true;
  last_goal_x_ = goal.x;
  last_goal_y_ = goal.y;
  if (!explore) return plan_single(pb, goal, goal_yaw_fixed, way, hook);

  // Warm start: the previously selected band first (it wins ties), then the others;
  // after a goal jump none (as the original clears its bands).
  if (best_ != 0) std::iter_swap(cands_.begin(), cands_.begin() + static_cast<std::ptrdiff_t>(best_));
  best_ = 0;
  const bool has_prev = !jumped && cands_[0].core.band().size() >= 2;
  std::vector<Candidate> old = has_prev ? std::move(cands_) : std::vector<Candidate>{};
  cands_.clear();
  for (Candidate& c : old) {
    if (c.core.band().size() < 2) continue;
    c.core.initialise(pb.state, goal, goal_yaw_fixed, way);
    c.sig = winding_signature(band_polyline(c.core.band()), clusters_);
    if (is_new(c.sig)) cands_.push_back(std::move(c));
  }
  if (cfg_.delete_detours && has_prev && !cands_.empty()) drop_detours();
  const std::size_t n_prev = has_prev ? std::min<std::size_t>(1, cands_.size()) : 0;

  // The band along the global path, if its class is new (the original's initial plan;
  // its global planner keeps it clear of obstacles). Target only, the straight line is
  // no such plan: it may run through a trunk, and the roadmap's bands of its class start
  // clear, so it only comes in below when nothing else does.
  const auto line_band = [&]() {
    Candidate c{TebCore(teb_), {}, 0.0};
    c.core.initialise(pb.state, goal, goal_yaw_fixed, way);
    c.sig = winding_signature(band_polyline(c.core.band()), clusters_);
    return c;
  };
  const bool has_plan = pb.global_path != nullptr && !pb.global_path->poses.empty();
  std::vector<double> path_sig;
  if (has_plan) {
    Candidate c = line_band();
    path_sig = c.sig;
    if (cands_.size() < static_cast<std::size_t>(cfg_.classes) && is_new(c.sig)) cands_.push_back(std::move(c));
  }
  // New classes from the roadmap.
  if (cands_.size() < static_cast<std::size_t>(cfg_.classes)) {
    std::vector<Pose2> way_points;
    explore_roadmap(cfg_, start, end, clusters_, teb_.min_obstacle_dist, SplitMix64(seed).next(),
                    [&](const std::vector<Point>& inner) {
                      std::vector<Point> poly{start};
                      poly.insert(poly.end(), inner.begin(), inner.end());
                      poly.push_back(end);
                      if (!is_new(winding_signature(poly, clusters_))) return true;
                      Candidate c{TebCore(teb_), {}, 0.0};
                      way_points.clear();
                      for (const Point& p : inner) way_points.push_back({p[0], p[1], 0.0});
                      c.core.initialise(pb.state, goal, goal_yaw_fixed, way_points);
                      c.sig = winding_signature(band_polyline(c.core.band()), clusters_);
                      if (is_new(c.sig)) cands_.push_back(std::move(c));
                      return cands_.size() < static_cast<std::size_t>(cfg_.classes);
                    });
  }
  if (cands_.empty()) cands_.push_back(line_band());

  // Optimise every band in order; keep those that stay finite.
  TebSolveInfo total;
  std::vector<TebSolveInfo> infos;
  std::vector<Candidate> ok;
  std::vector<char> was_prev;
  for (std::size_t i = 0; i < cands_.size(); ++i) {
    const TebSolveInfo info = cands_[i].core.optimise(pb, goal_yaw_fixed, hook);
    total.lm_iterations += info.lm_iterations;
    if (info.numerical_failure || !std::isfinite(info.final_cost)) {
      if (ok.empty() && i + 1 == cands_.size()) {
        // Every band failed: keep the last one so that the planner still holds a band.
        total.numerical_failure = true;
        total.final_cost = info.final_cost;
        Candidate c = std::move(cands_[i]);
        c.cost = info.final_cost;
        cands_.clear();
        cands_.push_back(std::move(c));
        best_ = 0;
        return total;
      }
      continue;
    }
    cands_[i].cost = info.final_cost;
    // The class of the band as optimised (LM may pull a band across a trunk; the next
    // plan's warm start then drops it as a duplicate).
    cands_[i].sig = winding_signature(band_polyline(cands_[i].core.band()), clusters_);
    infos.push_back(info);
    was_prev.push_back(i < n_prev);
    ok.push_back(std::move(cands_[i]));
  }
  cands_ = std::move(ok);
  // The cheapest by final cost; the previous winner's cost times the hysteresis, the
  // band in the global path's class times prefer_path; the first wins ties.
  double min_cost = std::numeric_limits<double>::infinity();
  best_ = 0;
  for (std::size_t i = 0; i < cands_.size(); ++i) {
    double c = cands_[i].cost;
    if (was_prev[i])
      c *= cfg_.hysteresis;
    else if (has_plan && same_class(cands_[i].sig, path_sig))
      c *= cfg_.prefer_path;
    if (c < min_cost) min_cost = c, best_ = i;
  }
  total.final_cost = infos[best_].final_cost;
  return total;
}

PlanResult HomotopyPlanner::result(const PlanningProblem& pb, const TebSolveInfo& info) {
  PlanResult res;
  res.iterations = info.lm_iterations;
  if (info.numerical_failure) {
    res.status = PlanStatus::kNumericalFailure;
    res.message = "the optimisation produced a non-finite band";
    return res;
  }
  if (!selected().feasible(pb)) {
    const int poses = selected().config().feasibility_check_poses;
    reset();
    res.status = PlanStatus::kNoSolution;
    res.message = "infeasible: one of the first " + std::to_string(poses) +
                  " poses is off the map or within feasibility_radius of an obstacle";
    return res;
  }
  res.trajectory = selected().band().to_trajectory();
  res.status = PlanStatus::kOk;
  return res;
}

}  // namespace capbench
