#include "capbench/baselines/hybrid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <queue>
#include <sstream>
#include <unordered_map>

#include "capbench/baselines/dubins.hpp"
#include "capbench/baselines/global_sources.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"

namespace capbench {

namespace ob = ompl::base;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * M_PI;
// Octile distance on an 8-connected grid exceeds the Euclidean one by at most
// sqrt(4 - 2 sqrt(2)) = 1.0824; dividing by it keeps the grid heuristic a lower bound.
constexpr double kOctileOverEuclid = 1.0823922002923940;

// 1D squared Euclidean distance transform (Felzenszwalb and Huttenlocher 2012): lower
// envelope of parabolas rooted at the sites, f = 0 at sites and +inf elsewhere.
void edt_1d(const double* f, int n, std::ptrdiff_t stride, double* out, std::vector<int>& v, std::vector<double>& z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const double fq = f[q * stride];
    if (!std::isfinite(fq)) continue;
    double s = -kInf;
    while (k >= 0) {
      const int p = v[k];
      s = ((fq + double(q) * q) - (f[p * stride] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : s;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) out[q * stride] = kInf;
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (j < k && z[j + 1] < q) ++j;
    const int p = v[j];
    out[q * stride] = double(q - p) * (q - p) + f[p * stride];
  }
}

// Per-query terrain layers at the map's samples.
struct Layers {
  int nx = 0, ny = 0;
  double res = 0.1;
  std::vector<float> slope_deg, roughness;  // plane fit over a (2k+1)^2 window
  std::vector<std::uint8_t> blocked;        // obstacle, or (terrain_block = slope) steeper than the limit
  std::vector<float> dist;                  // [m] to the nearest blocked sample centre
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * nx + i; }
};

Layers build_layers(const TerrainMap& map, const HybridAStarConfig& cfg) {
  const auto& hf = map.heightfield();
  Layers L;
  L.nx = hf.nx();
  L.ny = hf.ny();
  L.res = hf.resolution();
  const int nx = L.nx, ny = L.ny;
  const std::size_t n = static_cast<std::size_t>(nx) * ny;
  L.slope_deg.assign(n, 0.0f);
  L.roughness.assign(n, 0.0f);
  L.blocked.assign(n, 0);
  // Least-squares plane over a square window from summed-area tables of z, i z, j z
  // and z^2: on a full symmetric window the fit decouples, so each cell is O(1).
  const int k = std::max(1, static_cast<int>(std::lround(cfg.slope_window_m / L.res)));
  const std::size_t W = static_cast<std::size_t>(nx) + 1;
  std::vector<double> Sz(W * (ny + 1), 0.0), Si(W * (ny + 1), 0.0), Sj(W * (ny + 1), 0.0), Szz(W * (ny + 1), 0.0);
  for (int j = 0; j < ny; ++j) {
    double rz = 0, ri = 0, rj = 0, rzz = 0;
    for (int i = 0; i < nx; ++i) {
      const double z = hf.at(i, j);
      rz += z;
      ri += i * z;
      rj += j * z;
      rzz += z * z;
      const std::size_t a = (j + 1) * W + (i + 1), b = j * W + (i + 1);
      Sz[a] = Sz[b] + rz;
      Si[a] = Si[b] + ri;
      Sj[a] = Sj[b] + rj;
      Szz[a] = Szz[b] + rzz;
    }
  }
  auto box = [&](const std::vector<double>& S, int i0, int j0, int i1, int j1) {
    return S[(j1 + 1) * W + (i1 + 1)] - S[j0 * W + (i1 + 1)] - S[(j1 + 1) * W + i0] + S[j0 * W + i0];
  };
  const double m = 2.0 * k + 1.0, cnt = m * m;
  const double sxx = m * (k * (k + 1.0) * (2.0 * k + 1.0) / 3.0);  // sum of (i - ic)^2 over the window
  const double tan_lim = std::tan(cfg.max_slope_deg * M_PI / 180.0);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::size_t c = L.idx(i, j);
      double slope_tan, rough = 0.0;
      if (i - k >= 0 && j - k >= 0 && i + k < nx && j + k < ny) {
        const double sz = box(Sz, i - k, j - k, i + k, j + k);
        const double siz = box(Si, i - k, j - k, i + k, j + k) - i * sz;
        const double sjz = box(Sj, i - k, j - k, i + k, j + k) - j * sz;
        const double szz = box(Szz, i - k, j - k, i + k, j + k);
        const double a = siz / sxx, b = sjz / sxx;  // dz per sample step
        slope_tan = std::hypot(a, b) / L.res;
        const double ss = szz - sz * sz / cnt - a * siz - b * sjz;
        rough = std::sqrt(std::max(0.0, ss) / cnt);
      } else {
        slope_tan = hf.sample_gradient(i, j).norm();  // the window would leave the map
      }
      L.slope_deg[c] = static_cast<float>(std::atan(slope_tan) * 180.0 / M_PI);
      L.roughness[c] = static_cast<float>(rough);
      L.blocked[c] = map.obstacle_cell(i, j) || (cfg.terrain_block == TerrainBlock::kSlope && slope_tan > tan_lim);
    }
  }
  // Exact Euclidean distance to the nearest blocked sample, columns then rows.
  std::vector<double> f(n), g(n);
  for (std::size_t c = 0; c < n; ++c) f[c] = L.blocked[c] ? 0.0 : kInf;
  const int nmax = std::max(nx, ny);
  std::vector<int> v(nmax);
  std::vector<double> z(nmax + 1);
  for (int i = 0; i < nx; ++i) edt_1d(&f[i], ny, nx, &g[i], v, z);
  for (int j = 0; j < ny; ++j) edt_1d(&g[L.idx(0, j)], nx, 1, &f[L.idx(0, j)], v, z);
  L.dist.resize(n);
  for (std::size_t c = 0; c < n; ++c) L.dist[c] = static_cast<float>(std::sqrt(f[c]) * L.res);
  return L;
}

// 2D Dijkstra from the goal over a coarse grid whose cells are free when any of their
// samples could hold the robot's centre (no blocked sample within the inscribed
// radius): a relaxation of the real problem, so its distances are lower bounds.
struct GridHeuristic {
  int cx = 0, cy = 0, f = 1;
  double cell = 0.2;
  std::vector<double> d;
};

GridHeuristic build_heuristic(const Layers& L, const GridGeometry& g, const HybridAStarConfig& cfg, double inscribed,
                              double gx, double gy) {
  GridHeuristic H;
  H.f = std::max(1, static_cast<int>(std::lround(cfg.heuristic_resolution_m / L.res)));
  H.cell = H.f * L.res;
  H.cx = (L.nx + H.f - 1) / H.f;
  H.cy = (L.ny + H.f - 1) / H.f;
  const std::size_t nc = static_cast<std::size_t>(H.cx) * H.cy;
  std::vector<std::uint8_t> free(nc, 0);
  for (int j = 0; j < L.ny; ++j)
    for (int i = 0; i < L.nx; ++i)
      if (L.dist[L.idx(i, j)] >= inscribed) free[static_cast<std::size_t>(j / H.f) * H.cx + i / H.f] = 1;
  H.d.assign(nc, kInf);
  const int gi = std::clamp(g.nearest_i(gx), 0, L.nx - 1) / H.f, gj = std::clamp(g.nearest_j(gy), 0, L.ny - 1) / H.f;
  const std::size_t s = static_cast<std::size_t>(gj) * H.cx + gi;
  if (!free[s]) return H;
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  H.d[s] = 0.0;
  open.push({0.0, s});
  const double diag = H.cell * std::sqrt(2.0);
  while (!open.empty()) {
    const auto [dc, c] = open.top();
    open.pop();
    if (dc > H.d[c]) continue;
    const int ci = static_cast<int>(c % H.cx), cj = static_cast<int>(c / H.cx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (!di && !dj) continue;
        const int ni = ci + di, nj = cj + dj;
        if (ni < 0 || nj < 0 || ni >= H.cx || nj >= H.cy) continue;
        const std::size_t nn = static_cast<std::size_t>(nj) * H.cx + ni;
        if (!free[nn]) continue;
        const double nd = dc + ((di && dj) ? diag : H.cell);
        if (nd < H.d[nn]) {
          H.d[nn] = nd;
          open.push({nd, nn});
        }
      }
  }
  return H;
}

// Samples a Reeds-Shepp curve through OMPL, reusing one state space.
class ReedsSheppSampler {
 public:
  explicit ReedsSheppSampler(double radius) : space_(std::make_shared<ob::ReedsSheppStateSpace>(radius)), radius_(radius) {
    a_ = space_->allocState();
    b_ = space_->allocState();
    c_ = space_->allocState();
  }
  ~ReedsSheppSampler() {
    space_->freeState(a_);
    space_->freeState(b_);
    space_->freeState(c_);
  }
  ReedsSheppSampler(const ReedsSheppSampler&) = delete;
  ReedsSheppSampler& operator=(const ReedsSheppSampler&) = delete;

  ReedsSheppSamples sample(const Pose2& from, const Pose2& to, double step) const {
    set(a_, from);
    set(b_, to);
    ob::ReedsSheppStateSpace::ReedsSheppPath path = space_->reedsShepp(a_, b_);
    ReedsSheppSamples out;
    out.length_m = radius_ * path.length();
    for (double l : path.length_) out.reverse_m += l < 0 ? -l * radius_ : 0.0;
    const int n = std::max(1, static_cast<int>(std::ceil(out.length_m / step)));
    out.poses.reserve(n + 1);
    out.poses.push_back(from);
    bool first = false;  // `path` is already computed: interpolate along it
    for (int q = 1; q < n; ++q) {
      space_->interpolate(a_, b_, static_cast<double>(q) / n, first, path, c_);
      const auto* s = c_->as<ob::SE2StateSpace::StateType>();
      out.poses.push_back({s->getX(), s->getY(), wrap_angle(s->getYaw())});
    }
    out.poses.push_back(to);
    return out;
  }

 private:
  static void set(ob::State* st, const Pose2& p) {
    auto* s = st->as<ob::SE2StateSpace::StateType>();
    s->setXY(p.x, p.y);
    s->setYaw(p.yaw);
  }
  std::shared_ptr<ob::ReedsSheppStateSpace> space_;
  double radius_;
  ob::State *a_, *b_, *c_;
};

struct Node {
  double x, y, yaw, g;
  int parent;
  int motion;  // -1 start, 0..P-1 primitive, P.. spot turns
  bool closed;
};

struct Motion {
  double curvature = 0.0;  // [1/m]; spot turn when `spot` != 0
  double spot = 0.0;       // [rad] rotation on the spot
};

// Poses along a motion from p, the end included, spaced at most `step` apart.
void roll_out(const Pose2& p, const Motion& m, double length, double step, std::vector<Pose2>& out) {
  out.clear();
  if (m.spot != 0.0) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(m.spot) / (5.0 * M_PI / 180.0))));
    for (int q = 1; q <= n; ++q) out.push_back({p.x, p.y, wrap_angle(p.yaw + m.spot * q / n)});
    return;
  }
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int q = 1; q <= n; ++q) {
    const double s = length * q / n;
    if (m.curvature == 0.0) {
      out.push_back({p.x + s * std::cos(p.yaw), p.y + s * std::sin(p.yaw), p.yaw});
    } else {
      const double yaw = p.yaw + m.curvature * s;
      out.push_back({p.x + (std::sin(yaw) - std::sin(p.yaw)) / m.curvature,
                     p.y - (std::cos(yaw) - std::cos(p.yaw)) / m.curvature, wrap_angle(yaw)});
    }
  }
}

// The search's view of the terrain for one query: the layers, the footprint test and
// the step costs, with Uneven-Planner's PCA block evaluated lazily per map sample (a
// search visits a small part of the map, and each sample costs block_headings PCAs).
class SearchTerrain {
 public:
  SearchTerrain(const TerrainMap& map, const HybridAStarConfig& cfg, const FootprintCircles& circles)
      : map_(map), geo_(map.geometry()), cfg_(cfg), circles_(circles), L_(build_layers(map, cfg)) {
    clear_need_ = circles.radius_m + cfg.collision_margin_m + L_.res * M_SQRT1_2;
    if (cfg.terrain_block == TerrainBlock::kPca) pca_state_.assign(L_.blocked.size(), kUnknown);
  }
  const Layers& layers() const { return L_; }
  std::size_t sample(double x, double y) const {
    return L_.idx(std::clamp(geo_.nearest_i(x), 0, L_.nx - 1), std::clamp(geo_.nearest_j(y), 0, L_.ny - 1));
  }
  double dist_at(double x, double y) const { return static_cast<double>(L_.dist[sample(x, y)]); }
  // The PCA footprint at a sample fails the tilt or roughness bound at some heading.
  // A footprint reaching off the map says nothing (the back end's convention).
  bool pca_blocked(double x, double y) const {
    if (cfg_.terrain_block != TerrainBlock::kPca) return false;
    const std::size_t c = sample(x, y);
    std::uint8_t& st = pca_state_[c];
    if (st == kUnknown) {
      st = kFree;
      const double sx = geo_.x_of(static_cast<int>(c % L_.nx)), sy = geo_.y_of(static_cast<int>(c / L_.nx));
      for (int k = 0; k < cfg_.block_headings && st == kFree; ++k) {
        const TerrainSe3 t = terrain_pca(map_, {sx, sy, M_PI * k / cfg_.block_headings}, cfg_.pca);
        if (t.ok && !pca_passes(t)) st = kBlocked;
      }
    }
    return st == kBlocked;
  }
  bool pca_passes(const TerrainSe3& t) const {
    return t.cos_xi() >= cfg_.block_cos_xi_min && t.sigma <= cfg_.block_sigma_max;
  }
  // The footprint circles clear of blocked samples and, with the PCA block, the centre
  // on a free sample (Uneven-Planner tests its XY layer at the centre only).
  bool pose_free(const Pose2& p) const { return circles_free(p) && !pca_blocked(p.x, p.y); }
  // The start as Uneven-Planner tests it: the PCA at the start's own heading only (its
  // SE(2) occupancy), the footprint circles as for any pose.
  bool start_free(const Pose2& p) const {
    if (!circles_free(p)) return false;
    if (cfg_.terrain_block != TerrainBlock::kPca) return true;
    const TerrainSe3 t = terrain_pca(map_, p, cfg_.pca);
    return !t.ok || pca_passes(t);
  }
  bool circles_free(const Pose2& p) const {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (double o : circles_.offsets_m) {
      const double x = p.x + o * c, y = p.y + o * s;
      if (!map_.contains(x, y) || dist_at(x, y) < clear_need_) return false;
    }
    return true;
  }
  // Terrain cost of driving ds [m] past (x, y).
  double step_cost(double x, double y, double ds) const {
    const std::size_t c = sample(x, y);
    const double sl = L_.slope_deg[c] / cfg_.max_slope_deg;
    return ds * (1.0 + cfg_.w_slope * sl * sl + cfg_.w_roughness * L_.roughness[c] / cfg_.roughness_ref_m);
  }
  // Uneven-Planner's per-primitive roughness cost at the primitive's end pose.
  double sigma_cost(const Pose2& end) const {
    if (cfg_.w_sigma_step == 0.0) return 0.0;
    const TerrainSe3 t = terrain_pca(map_, end, cfg_.pca);
    return t.ok ? cfg_.w_sigma_step * t.sigma : 0.0;
  }

 private:
  static constexpr std::uint8_t kUnknown = 2, kFree = 0, kBlocked = 1;
  const TerrainMap& map_;
  const GridGeometry& geo_;
  const HybridAStarConfig& cfg_;
  const FootprintCircles& circles_;
  Layers L_;
  double clear_need_ = 0.0;
  mutable std::vector<std::uint8_t> pca_state_;
};

}  // namespace

// ---- config -------------------------------------------------------------------

const std::vector<std::pair<TerrainBlock, std::string>>& terrain_block_names() {
  static const std::vector<std::pair<TerrainBlock, std::string>> names = {{TerrainBlock::kSlope, "slope"},
                                                                          {TerrainBlock::kPca, "pca"}};
  return names;
}

const std::vector<std::pair<HeuristicForm, std::string>>& heuristic_form_names() {
  static const std::vector<std::pair<HeuristicForm, std::string>> names = {{HeuristicForm::kGrid, "grid"},
                                                                           {HeuristicForm::kEuclidean, "euclidean"}};
  return names;
}

const std::vector<std::pair<AnalyticCurve, std::string>>& analytic_curve_names() {
  static const std::vector<std::pair<AnalyticCurve, std::string>> names = {
      {AnalyticCurve::kReedsSheppForward, "reeds_shepp_forward"}, {AnalyticCurve::kDubins, "dubins"}};
  return names;
}

HybridAStarConfig HybridAStarConfig::preset(const std::string& name, const std::string& prefix) {
  HybridAStarConfig c;
  if (name == "capbench") return c;
  if (name == "uneven") {
    // kino_astar.h / .cpp and plan_manager/params/run_hill.yaml (kino_astar:, uneven_map:).
    c.preset_name = name;
    c.heading_bins = 2;         // yaw_resolution 3.15 rad over 2 pi
    c.xy_resolution_m = 0.05;   // the uneven map's xy_resolution
    c.step_m = 0.15;            // max_vel 0.5 m/s x time_interval 0.3 s (its slower 0.075 m arcs are left out)
    c.min_turn_radius_m = 0.26 / std::tan(0.5);  // wheel_base / tan(max_steer): 0.476 m
    c.arcs_per_side = 2;        // steer 0.25 and 0.5 rad (curvature tan(steer) / wheel_base, here 1.05 and 2.1)
    c.turn_in_place = false;    // a car
    c.arc_cost_factor = 0.25;   // weight_so2 0.5 x max_steer 0.5 rad at the tightest arc, linear in curvature
    c.terrain_block = TerrainBlock::kPca;
    c.block_cos_xi_min = 0.8;   // min_cnormal
    c.block_sigma_max = 0.05;   // max_rho
    c.w_slope = 0.0;            // no slope cost
    c.w_roughness = 0.0;
    c.w_sigma_step = 10.0;      // weight_sigma
    c.heuristic = HeuristicForm::kEuclidean;
    c.heuristic_weight = 1.0001;  // lambda_heu 1 x tie_breaker 1 + 1e-4
    c.analytic_distance_m = 1.0;  // oneshot_range
    c.analytic_interval = 1;      // at every node popped in range
    c.analytic_heading_offsets_deg = {0.0};  // one goal heading (the original's is given; here the bearing)
    c.analytic_allow_reverse = false;        // a Dubins shot: forward only
    c.analytic_curve = AnalyticCurve::kDubins;  // the original's (capbench's own Dubins, dubins.hpp)
    c.collision_step_m = 0.06;  // collision_interval
    c.goal_tolerance_m = 0.05;  // the original ends through its shot only: a disc of a bin or so
    return c;
  }
  throw InputError("<cli>", prefix + ".preset", "unknown preset '" + excerpt(name) + "' (known: capbench, uneven)");
}

void HybridAStarConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto open_range = [](std::string unit, double lo, double hi, std::string doc) {
    settings::Spec s = above(std::move(unit), lo, hi, std::move(doc));
    s.hi_open = true;
    return s;
  };
  v.choice("preset", preset_name, preset_names(),
           settings::described("the settings the others start from: capbench's or Uneven-Planner's front end"));
  v.integer("heading_bins", heading_bins, closed("", 2, 720, "heading bins over 2 pi"));
  v.number("xy_resolution_m", xy_resolution_m, above("m", 0, inf, "bin size in x and y"));
  v.number("step_m", step_m, above("m", 0, inf, "arc length of one forward primitive (> xy_resolution_m)"));
  v.number("min_turn_radius_m", min_turn_radius_m,
           above("m", 0, inf, "tightest primitive arc, also the Reeds-Shepp radius"));
  v.integer("arcs_per_side", arcs_per_side,
            closed("", 0, 8, "arcs of curvature k / arcs_per_side / min_turn_radius per side, k = 1..n"));
  v.flag("turn_in_place", turn_in_place, settings::described("add rotations on the spot by +-turn_in_place_step_deg"));
  v.number("turn_in_place_step_deg", turn_in_place_step_deg,
           open_range("deg", 0, 180, "rotation of one turn on the spot"));
  v.number("turn_in_place_cost_m_per_rad", turn_in_place_cost_m_per_rad,
           closed("m/rad", 0, inf, "path-length equivalent of rotating on the spot"));
  v.number("arc_cost_factor", arc_cost_factor,
           closed("", 0, inf, "extra cost per metre of arc at the tightest radius"));
  v.number("max_slope_deg", max_slope_deg,
           open_range("deg", 0, 90, "cells steeper than this (plane fit over slope_window_m) are untraversable"));
  v.number("slope_window_m", slope_window_m, above("m", 0, inf, "half-width of the plane fit for slope and roughness"));
  v.number("w_slope", w_slope, closed("", 0, inf, "cost per metre times (slope / max_slope)^2"));
  v.number("w_roughness", w_roughness, closed("", 0, inf, "cost per metre times roughness / roughness_ref_m"));
  v.number("roughness_ref_m", roughness_ref_m,
           above("m", 0, inf, "RMS plane-fit residual that costs w_roughness per metre"));
  settings::enumeration(v, "terrain_block", terrain_block, terrain_block_names(),
                        settings::described("blocked ground besides obstacles: slope (steeper than max_slope_deg) "
                                            "or pca (the PCA footprint fails a bound at any heading)"));
  v.number("block_cos_xi_min", block_cos_xi_min,
           closed("", 0, 1, "terrain_block pca: a heading with cos(xi) below this blocks the sample"));
  v.number("block_sigma_max", block_sigma_max,
           above("", 0, inf, "terrain_block pca: a heading with sigma above this blocks it (unit of sigma_form)"));
  v.integer("block_headings", block_headings,
            closed("", 1, 720, "terrain_block pca: headings tried per sample, k pi / n for k = 0..n-1"));
  v.number("w_sigma_step", w_sigma_step, closed("", 0, inf, "cost per primitive times the PCA sigma at its end pose"));
  pca.fields(v);
  v.number("collision_margin_m", collision_margin_m, closed("m", 0, inf, "added to the footprint's covering circles"));
  v.number("collision_step_m", collision_step_m, above("m", 0, inf, "spacing of footprint checks along a primitive"));
  v.number("heuristic_resolution_m", heuristic_resolution_m, above("m", 0, inf, "grid of the 2D Dijkstra heuristic"));
  v.number("heuristic_weight", heuristic_weight, closed("", 1, inf, "inflation of the heuristic (1: optimal search)"));
  settings::enumeration(v, "heuristic", heuristic, heuristic_form_names(),
                        settings::described("cost-to-go: grid (max of Euclid and a 2D Dijkstra) or euclidean"));
  v.number("analytic_distance_m", analytic_distance_m,
           closed("m", 0, inf, "try the Reeds-Shepp expansion within this distance of the goal"));
  v.integer("analytic_interval", analytic_interval, closed("", 1, inf, "... on every n-th expansion"));
  v.numbers("analytic_heading_offsets_deg", analytic_heading_offsets_deg, 0, 36,
            closed("deg", -180, 180, "goal headings tried by the expansion, relative to the bearing to the goal"));
  v.flag("analytic_allow_reverse", analytic_allow_reverse,
         settings::described("accept Reeds-Shepp curves with reverse segments"));
  settings::enumeration(v, "analytic_curve", analytic_curve, analytic_curve_names(),
                        settings::described("curve of the analytic expansion: reeds_shepp_forward (OMPL's, "
                                            "rejected when it reverses) or dubins (forward only, the original's)"));
  v.number("goal_tolerance_m", goal_tolerance_m, above("m", 0, inf, "a node this close to the goal ends the search"));
  v.integer("max_expansions", max_expansions, closed("", 1, inf, "bound on popped nodes: no_solution when exhausted"));
  v.number("path_spacing_m", path_spacing_m, above("m", 0, inf, "spacing of the returned poses"));
}

void HybridAStarConfig::set(const std::string& key, const std::string& value) {
  if (key == "preset") {
    *this = preset(value);
    return;
  }
  if (!settings::set(settings::of(*this), key, value, "<cli>", "hybrid_astar."))
    settings::unknown_key(settings::of(*this), key, "<cli>", "hybrid_astar.");
}

void HybridAStarConfig::validate(const std::string& prefix) const {
  settings::validate(settings::of(*this), "<config>", prefix + ".");
  if (!(step_m > xy_resolution_m)) {
    std::ostringstream s;
    s << "= " << step_m << ": must exceed xy_resolution_m (" << xy_resolution_m << ") so a step leaves its bin";
    throw InputError("<config>", prefix + ".step_m", s.str());
  }
}

FootprintCircles cover_footprint(double length, double width, int circles) {
  FootprintCircles fc;
  const double seg = length / circles;
  for (int k = 0; k < circles; ++k) fc.offsets_m.push_back(-0.5 * length + seg * (k + 0.5));
  fc.radius_m = std::hypot(0.5 * seg, 0.5 * width);
  fc.inscribed_radius_m = 0.5 * std::min(length, width);
  return fc;
}

ReedsSheppSamples reeds_shepp_samples(const Pose2& from, const Pose2& to, double radius, double step) {
  return ReedsSheppSampler(radius).sample(from, to, step);
}

HybridAStar::HybridAStar(const RobotSpec& robot, HybridAStarConfig cfg)
    : robot_(robot), cfg_(std::move(cfg)), circles_(cover_footprint(robot.body_length, robot.body_width)) {
  cfg_.validate();
}

HybridAStar::~HybridAStar() = default;

GlobalPlanResult HybridAStar::plan(const TerrainMap& map, const Pose2& start, double goal_x, double goal_y) {
  stats_ = {};
  GlobalPlanResult res;
  res.path.spacing = cfg_.path_spacing_m;
  const auto& geo = map.geometry();
  auto fail = [&](PlanStatus s, const std::string& msg) {
    res.status = s;
    res.message = msg;
    return res;
  };
  auto fmt = [](double x, double y) {
    std::ostringstream s;
    s << "(" << x << ", " << y << ")";
    return s.str();
  };
  if (!std::isfinite(start.x) || !std::isfinite(start.y) || !std::isfinite(start.yaw) || !map.contains(start.x, start.y))
    return fail(PlanStatus::kInfeasibleStart, "start " + fmt(start.x, start.y) + " is off the map");
  if (!std::isfinite(goal_x) || !std::isfinite(goal_y) || !map.contains(goal_x, goal_y))
    return fail(PlanStatus::kInfeasibleStart, "goal " + fmt(goal_x, goal_y) + " is off the map");

  const SearchTerrain terrain(map, cfg_, circles_);
  const Layers& L = terrain.layers();
  const auto pose_free = [&terrain](const Pose2& p) { return terrain.pose_free(p); };
  const auto step_cost = [&terrain](double x, double y, double ds) { return terrain.step_cost(x, y, ds); };
  const bool pca = cfg_.terrain_block == TerrainBlock::kPca;

  if (!terrain.start_free(start))
    return fail(PlanStatus::kInfeasibleStart,
                "start " + fmt(start.x, start.y) + ": the footprint overlaps an obstacle or " +
                    (pca ? std::string("ground failing hybrid_astar.block_cos_xi_min or block_sigma_max")
                         : std::string("ground steeper than hybrid_astar.max_slope_deg")));
  if (terrain.dist_at(goal_x, goal_y) < circles_.inscribed_radius_m || terrain.pca_blocked(goal_x, goal_y))
    return fail(PlanStatus::kInfeasibleStart,
                "goal " + fmt(goal_x, goal_y) + " is within the robot's half width of an obstacle or " +
                    (pca ? std::string("on ground failing hybrid_astar.block_cos_xi_min or block_sigma_max")
                         : std::string("of ground steeper than hybrid_astar.max_slope_deg")));

  const bool grid = cfg_.heuristic == HeuristicForm::kGrid;
  const GridHeuristic H =
      grid ? build_heuristic(L, geo, cfg_, circles_.inscribed_radius_m, goal_x, goal_y) : GridHeuristic{};
  const double slack = H.cell * std::sqrt(2.0);
  auto heuristic = [&](double x, double y) {
    const double e = std::hypot(goal_x - x, goal_y - y);
    if (!grid) return cfg_.heuristic_weight * e;
    const int i = std::clamp(geo.nearest_i(x), 0, L.nx - 1) / H.f, j = std::clamp(geo.nearest_j(y), 0, L.ny - 1) / H.f;
    const double dg = H.d[static_cast<std::size_t>(j) * H.cx + i];
    // A node within goal_tolerance_m ends the search, so the cost to go is bounded by
    // the distance to the tolerance disc, not to the goal itself.
    return cfg_.heuristic_weight * std::max(0.0, std::max(e, dg / kOctileOverEuclid - slack) - cfg_.goal_tolerance_m);
  };
  if (!std::isfinite(heuristic(start.x, start.y)))
    return fail(PlanStatus::kNoSolution,
                "the goal is not connected to the start through ground the robot's centre can cross");

  // Motion set: straight, arcs to both sides, turns on the spot.
  std::vector<Motion> motions;
  motions.push_back({0.0, 0.0});
  for (int k = 1; k <= cfg_.arcs_per_side; ++k) {
    const double kappa = static_cast<double>(k) / cfg_.arcs_per_side / cfg_.min_turn_radius_m;
    motions.push_back({kappa, 0.0});
    motions.push_back({-kappa, 0.0});
  }
  if (cfg_.turn_in_place) {
    const double a = cfg_.turn_in_place_step_deg * M_PI / 180.0;
    motions.push_back({0.0, a});
    motions.push_back({0.0, -a});
  }

  const int nbx = static_cast<int>(std::floor(geo.size_x() / cfg_.xy_resolution_m)) + 1;
  const int nby = static_cast<int>(std::floor(geo.size_y() / cfg_.xy_resolution_m)) + 1;
  const int nbh = cfg_.heading_bins;
  auto bin_of = [&](const Pose2& p) -> std::size_t {
    const int bx = std::clamp(static_cast<int>(std::floor((p.x - geo.origin_x) / cfg_.xy_resolution_m)), 0, nbx - 1);
    const int by = std::clamp(static_cast<int>(std::floor((p.y - geo.origin_y) / cfg_.xy_resolution_m)), 0, nby - 1);
    double a = std::fmod(p.yaw, kTwoPi);
    if (a < 0) a += kTwoPi;
    const int bh = std::min(nbh - 1, static_cast<int>(std::floor(a / kTwoPi * nbh)));
    return (static_cast<std::size_t>(by) * nbx + bx) * nbh + bh;
  };
  // Bin -> node id. A search touches a few thousand of the millions of bins, so a hash
  // map beats clearing a dense array on every query.
  std::unordered_map<std::size_t, int> bin_node;
  bin_node.reserve(1 << 15);
  auto node_in = [&bin_node](std::size_t b) {
    const auto it = bin_node.find(b);
    return it == bin_node.end() ? -1 : it->second;
  };
  std::vector<Node> nodes;
  nodes.reserve(1 << 16);
  using Item = std::pair<double, int>;  // (f, node id): ties pop the older node first
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  nodes.push_back({start.x, start.y, wrap_angle(start.yaw), 0.0, -1, -1, false});
  bin_node[bin_of(start)] = 0;
  open.push({heuristic(start.x, start.y), 0});

  ReedsSheppSampler rs(cfg_.min_turn_radius_m);
  std::vector<Pose2> roll;
  int goal_node = -1;
  std::vector<Pose2> tail;  // analytic expansion or final approach, after goal_node
  double best_tail_cost = kInf;

  while (!open.empty() && stats_.expansions < cfg_.max_expansions) {
    const int id = open.top().second;
    open.pop();
    if (nodes[id].closed) continue;
    const Pose2 np{nodes[id].x, nodes[id].y, nodes[id].yaw};
    if (node_in(bin_of(np)) != id) continue;  // replaced by a cheaper node of the same bin
    nodes[id].closed = true;
    ++stats_.expansions;
    const double dgoal = std::hypot(goal_x - np.x, goal_y - np.y);
    if (dgoal <= cfg_.goal_tolerance_m) {
      goal_node = id;
      // Close the last gap with a straight segment where it is free.
      Motion straight;
      const double bearing = std::atan2(goal_y - np.y, goal_x - np.x);
      std::vector<Pose2> seg;
      if (dgoal > 1e-9) {
        const Pose2 from{np.x, np.y, bearing};
        roll_out(from, straight, dgoal, cfg_.collision_step_m, seg);
        bool ok = true;
        double cost = 0.0;
        Pose2 prev = from;
        for (const auto& q : seg) {
          ok = ok && pose_free(q);
          cost += step_cost(q.x, q.y, std::hypot(q.x - prev.x, q.y - prev.y));
          prev = q;
        }
        if (ok) {
          tail = seg;
          best_tail_cost = cost;
        }
      }
      break;
    }
    if (dgoal <= cfg_.analytic_distance_m && (stats_.expansions - 1) % cfg_.analytic_interval == 0) {
      const double bearing = std::atan2(goal_y - np.y, goal_x - np.x);
      for (double off : cfg_.analytic_heading_offsets_deg) {
        const Pose2 goal{goal_x, goal_y, wrap_angle(bearing + off * M_PI / 180.0)};
        ReedsSheppSamples c;
        if (cfg_.analytic_curve == AnalyticCurve::kDubins) {
          c.poses = dubins_sample(np, dubins_shortest(np, goal, cfg_.min_turn_radius_m), cfg_.collision_step_m);
          c.poses.back() = goal;
        } else {
          c = rs.sample(np, goal, cfg_.collision_step_m);
          if (c.reverse_m > 1e-9 && !cfg_.analytic_allow_reverse) continue;
        }
        bool ok = true;
        double cost = 0.0;
        for (std::size_t q = 1; q < c.poses.size() && ok; ++q) {
          ok = pose_free(c.poses[q]);
          cost += step_cost(c.poses[q].x, c.poses[q].y,
                            std::hypot(c.poses[q].x - c.poses[q - 1].x, c.poses[q].y - c.poses[q - 1].y));
        }
        if (ok && cost < best_tail_cost) {
          best_tail_cost = cost;
          tail.assign(c.poses.begin() + 1, c.poses.end());
        }
      }
      if (std::isfinite(best_tail_cost)) {
        goal_node = id;
        stats_.analytic = true;
        break;
      }
    }
    for (std::size_t m = 0; m < motions.size(); ++m) {
      const Motion& mo = motions[m];
      roll_out(np, mo, cfg_.step_m, cfg_.collision_step_m, roll);
      bool ok = true;
      double cost = 0.0;
      Pose2 prev = np;
      for (const auto& q : roll) {
        if (!pose_free(q)) {
          ok = false;
          break;
        }
        if (mo.spot == 0.0) {
          const double ds = std::hypot(q.x - prev.x, q.y - prev.y);
          cost += step_cost(q.x, q.y, ds) + ds * cfg_.arc_cost_factor * std::abs(mo.curvature) * cfg_.min_turn_radius_m;
        }
        prev = q;
      }
      if (!ok) continue;
      if (mo.spot != 0.0) cost = std::abs(mo.spot) * cfg_.turn_in_place_cost_m_per_rad;
      const Pose2& e = roll.back();
      cost += terrain.sigma_cost(e);
      const std::size_t b = bin_of(e);
      const double g = nodes[id].g + cost;
      const int other = node_in(b);
      if (other >= 0 && (nodes[other].closed || nodes[other].g <= g)) continue;
      const int nid = static_cast<int>(nodes.size());
      nodes.push_back({e.x, e.y, e.yaw, g, id, static_cast<int>(m), false});
      bin_node[b] = nid;
      open.push({g + heuristic(e.x, e.y), nid});
    }
  }
  if (goal_node < 0) {
    std::ostringstream s;
    s << (open.empty() ? "search space exhausted" : "hybrid_astar.max_expansions reached") << " after "
      << stats_.expansions << " expansions";
    return fail(PlanStatus::kNoSolution, s.str());
  }
  // Rebuild the poses by rolling each node's motion out from its parent again.
  std::vector<int> chain;
  for (int c = goal_node; c >= 0; c = nodes[c].parent) chain.push_back(c);
  std::reverse(chain.begin(), chain.end());
  std::vector<Pose2> pts{{start.x, start.y, wrap_angle(start.yaw)}};
  for (std::size_t k = 1; k < chain.size(); ++k) {
    const Node& par = nodes[nodes[chain[k]].parent];
    roll_out({par.x, par.y, par.yaw}, motions[nodes[chain[k]].motion], cfg_.step_m, cfg_.collision_step_m, roll);
    pts.insert(pts.end(), roll.begin(), roll.end());
  }
  pts.insert(pts.end(), tail.begin(), tail.end());
  stats_.cost = nodes[goal_node].g + (std::isfinite(best_tail_cost) ? best_tail_cost : 0.0);
  res.path = resample_path(pts, cfg_.path_spacing_m);
  res.status = PlanStatus::kOk;
  return res;
}

}  // namespace capbench
