#include "capbench/worlds/terrain_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace capbench {

namespace {
// Felzenszwalb-Huttenlocher squared distance transform along one line, also
// returning which site is nearest. f[k] is 0 at sites and +inf elsewhere.
void dt_1d(const std::vector<double>& f, const std::vector<int>& site_in, int n, std::vector<double>& d,
           std::vector<int>& site_out, std::vector<int>& v, std::vector<double>& z) {
  int k = 0;
  int first = -1;
  for (int q = 0; q < n; ++q) {
    if (std::isfinite(f[q])) {
      first = q;
      break;
    }
  }
  if (first < 0) {
    std::fill(d.begin(), d.begin() + n, std::numeric_limits<double>::infinity());
    std::fill(site_out.begin(), site_out.begin() + n, -1);
    return;
  }
  v[0] = first;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = first + 1; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    double s;
    while (true) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * q - 2.0 * p);
      if (s <= z[k] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const int p = v[k];
    d[q] = double(q - p) * (q - p) + f[p];
    site_out[q] = site_in[p];
  }
}
}  // namespace

TerrainMap::TerrainMap(Heightfield hf, TerrainMapOptions options) : hf_(std::move(hf)), opt_(options) {
  const int nx = hf_.nx(), ny = hf_.ny();
  const double res = hf_.resolution();
  obstacle_.assign(static_cast<std::size_t>(nx) * ny, 0);
  nearest_.assign(obstacle_.size(), -1);
  const double tan_lim = std::tan(opt_.obstacle_slope_deg * M_PI / 180.0);
  const int r = std::max(1, static_cast<int>(std::ceil(opt_.obstacle_radius_m / res)));
  // The disc of neighbours once, each with its threshold: a step counts where it
  // exceeds both obstacle_step_m and the slope limit over that distance.
  struct Offset {
    int di, dj;
    double threshold;
  };
  std::vector<Offset> disc;
  for (int dj = -r; dj <= r; ++dj) {
    for (int di = -r; di <= r; ++di) {
      if (di == 0 && dj == 0) continue;
      const double dist2 = double(di * di + dj * dj);
      if (dist2 > double(r) * r) continue;
      disc.push_back({di, dj, std::max(opt_.obstacle_step_m, tan_lim * std::sqrt(dist2) * res)});
    }
  }
  // A sufficient test for "no obstacle" first: every disc offset at Chebyshev distance
  // k lies in the (2k+1)^2 square around the cell, and its threshold is at least
  // T_k = max(step, tan(slope) * k * res) (its Euclidean distance is >= k cells); so
  // when h - min(square k) <= T_k for every k, no offset can exceed its threshold and the
  // full disc test below (which decides) would find nothing.
  std::vector<std::vector<double>> sq_min(static_cast<std::size_t>(r) + 1);
  std::vector<double> sq_thr(static_cast<std::size_t>(r) + 1, 0.0);
  {
    std::vector<double> row_min(obstacle_.size());  // min over columns i - k .. i + k
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) row_min[idx(i, j)] = hf_.at(i, j);
    for (int k = 1; k <= r; ++k) {
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double& m = row_min[idx(i, j)];
          if (i - k >= 0) m = std::min(m, hf_.at(i - k, j));
          if (i + k < nx) m = std::min(m, hf_.at(i + k, j));
        }
      std::vector<double>& sq = sq_min[static_cast<std::size_t>(k)];
      sq.resize(obstacle_.size());
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double m = row_min[idx(i, j)];
          for (int jj = std::max(0, j - k); jj <= std::min(ny - 1, j + k); ++jj) m = std::min(m, row_min[idx(i, jj)]);
          sq[idx(i, j)] = m;
        }
      sq_thr[static_cast<std::size_t>(k)] = std::max(opt_.obstacle_step_m, tan_lim * k * res);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double h = hf_.at(i, j);
      bool maybe = false;
      for (int k = 1; k <= r && !maybe; ++k)
        maybe = h - sq_min[static_cast<std::size_t>(k)][idx(i, j)] > sq_thr[static_cast<std::size_t>(k)];
      if (!maybe) continue;
      const bool interior = i >= r && j >= r && i + r < nx && j + r < ny;
      bool obs = false;
      for (const Offset& o : disc) {
        const int ii = i + o.di, jj = j + o.dj;
        if (!interior && (ii < 0 || ii >= nx || jj < 0 || jj >= ny)) continue;
        if (h - hf_.at(ii, jj) > o.threshold) {
          obs = true;
          break;
        }
      }
      if (obs) {
        obstacle_[idx(i, j)] = 1;
        ++n_obstacles_;
      }
    }
  }
  if (n_obstacles_ == 0) return;
  // Exact Euclidean distance transform with nearest-site tracking, in two passes.
  const int n = std::max(nx, ny);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> site_in(n), site_out(n), v(n);
  std::vector<double> col_d(obstacle_.size());
  std::vector<int> col_site(obstacle_.size());
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      f[j] = obstacle_[idx(i, j)] ? 0.0 : std::numeric_limits<double>::infinity();
      site_in[j] = static_cast<int>(idx(i, j));
    }
    dt_1d(f, site_in, ny, d, site_out, v, z);
    for (int j = 0; j < ny; ++j) {
      col_d[idx(i, j)] = d[j];
      col_site[idx(i, j)] = site_out[j];
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      f[i] = col_d[idx(i, j)];
      site_in[i] = col_site[idx(i, j)];
    }
    dt_1d(f, site_in, nx, d, site_out, v, z);
    for (int i = 0; i < nx; ++i) nearest_[idx(i, j)] = site_out[i];
  }
}

bool TerrainMap::is_obstacle(double x, double y) const {
  if (!contains(x, y)) return false;
  const auto& g = geometry();
  const int i = std::clamp(g.nearest_i(x), 0, g.nx - 1), j = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  return obstacle_cell(i, j);
}

bool TerrainMap::nearest_obstacle(double x, double y, Eigen::Vector2d* centre) const {
  if (n_obstacles_ == 0) return false;
  const auto& g = geometry();
  const int i = std::clamp(g.nearest_i(x), 0, g.nx - 1), j = std::clamp(g.nearest_j(y), 0, g.ny - 1);
  const int s = nearest_[idx(i, j)];
  if (s < 0) return false;
  *centre = Eigen::Vector2d(g.x_of(s % g.nx), g.y_of(s / g.nx));
  return true;
}

double TerrainMap::clearance(double x, double y) const {
  Eigen::Vector2d c;
  if (!nearest_obstacle(x, y, &c)) return std::numeric_limits<double>::infinity();
  return (c - Eigen::Vector2d(x, y)).norm();
}

}  // namespace capbench
