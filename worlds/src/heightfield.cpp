#include "capbench/worlds/heightfield.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "capbench/worlds/error.hpp"

namespace capbench {

bool GridGeometry::contains(double x, double y) const {
  const double eps = 1e-9 * resolution;
  return x >= origin_x - eps && y >= origin_y - eps && x <= x_max() + eps && y <= y_max() + eps;
}

Heightfield::Heightfield(GridGeometry geometry, std::vector<double> heights, const std::string& source)
    : g_(geometry), h_(std::move(heights)) {
  if (!(g_.resolution > 0.0) || !std::isfinite(g_.resolution)) {
    std::ostringstream s;
    s << "= " << g_.resolution << ": must be > 0";
    throw InputError(source, "resolution", s.str());
  }
  if (!std::isfinite(g_.origin_x) || !std::isfinite(g_.origin_y)) throw InputError(source, "origin", "must be finite");
  if (g_.nx < 2 || g_.ny < 2) throw InputError(source, "size", "a heightfield needs at least 2 x 2 samples");
  if (h_.size() != static_cast<std::size_t>(g_.nx) * g_.ny) {
    throw InputError(source, "heights", "expected " + std::to_string(g_.nx * g_.ny) + " samples, got " +
                                            std::to_string(h_.size()));
  }
  z_min_ = h_[0];
  z_max_ = h_[0];
  for (std::size_t k = 0; k < h_.size(); ++k) {
    const double v = h_[k];
    if (!std::isfinite(v)) {
      std::ostringstream s;
      s << "sample (" << k % g_.nx << ", " << k / g_.nx << ") is " << v << ": heights must be finite";
      throw InputError(source, "heights", s.str());
    }
    z_min_ = std::min(z_min_, v);
    z_max_ = std::max(z_max_, v);
  }
}

Heightfield::Heightfield(GridGeometry geometry, std::vector<double> heights, std::vector<std::uint8_t> filled,
                         const std::string& source)
    : Heightfield(geometry, std::move(heights), source) {
  if (!filled.empty() && filled.size() != h_.size())
    throw InputError(source, "filled", "expected " + std::to_string(h_.size()) + " mask entries, got " +
                                           std::to_string(filled.size()));
  // All zeros is the same as no mask: keep "empty means nothing filled" the one form.
  if (std::any_of(filled.begin(), filled.end(), [](std::uint8_t f) { return f != 0; })) filled_ = std::move(filled);
}

bool Heightfield::filled_at(double x, double y) const {
  if (filled_.empty()) return false;
  return filled(std::clamp(g_.nearest_i(x), 0, g_.nx - 1), std::clamp(g_.nearest_j(y), 0, g_.ny - 1));
}

std::size_t Heightfield::filled_count() const {
  return static_cast<std::size_t>(std::count_if(filled_.begin(), filled_.end(), [](std::uint8_t f) { return f != 0; }));
}

namespace {
struct Cell {
  int i, j;
  double fx, fy;  // fractions in [0, 1]
};
Cell locate(const GridGeometry& g, double x, double y) {
  double u = (x - g.origin_x) / g.resolution;
  double v = (y - g.origin_y) / g.resolution;
  u = std::clamp(u, 0.0, static_cast<double>(g.nx - 1));
  v = std::clamp(v, 0.0, static_cast<double>(g.ny - 1));
  int i = std::min(static_cast<int>(u), g.nx - 2);
  int j = std::min(static_cast<int>(v), g.ny - 2);
  return {i, j, u - i, v - j};
}
}  // namespace

double Heightfield::height(double x, double y) const {
  const Cell c = locate(g_, x, y);
  const double h00 = at(c.i, c.j), h10 = at(c.i + 1, c.j), h01 = at(c.i, c.j + 1), h11 = at(c.i + 1, c.j + 1);
  return (1 - c.fy) * ((1 - c.fx) * h00 + c.fx * h10) + c.fy * ((1 - c.fx) * h01 + c.fx * h11);
}

Eigen::Vector2d Heightfield::sample_gradient(int i, int j) const {
  const double r = g_.resolution;
  double gx, gy;
  if (i == 0) gx = (at(1, j) - at(0, j)) / r;
  else if (i == g_.nx - 1) gx = (at(i, j) - at(i - 1, j)) / r;
  else gx = (at(i + 1, j) - at(i - 1, j)) / (2 * r);
  if (j == 0) gy = (at(i, 1) - at(i, 0)) / r;
  else if (j == g_.ny - 1) gy = (at(i, j) - at(i, j - 1)) / r;
  else gy = (at(i, j + 1) - at(i, j - 1)) / (2 * r);
  return {gx, gy};
}

Eigen::Vector2d Heightfield::gradient(double x, double y) const {
  const Cell c = locate(g_, x, y);
  const Eigen::Vector2d g00 = sample_gradient(c.i, c.j), g10 = sample_gradient(c.i + 1, c.j);
  const Eigen::Vector2d g01 = sample_gradient(c.i, c.j + 1), g11 = sample_gradient(c.i + 1, c.j + 1);
  return (1 - c.fy) * ((1 - c.fx) * g00 + c.fx * g10) + c.fy * ((1 - c.fx) * g01 + c.fx * g11);
}

Eigen::Vector3d Heightfield::normal(double x, double y) const {
  const Eigen::Vector2d g = gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Heightfield::slope_rad(double x, double y) const { return std::atan(gradient(x, y).norm()); }

Heightfield Heightfield::crop(double cx, double cy, double size_x, double size_y) const {
  const int i0 = std::max(0, g_.nearest_i(cx - size_x / 2));
  const int j0 = std::max(0, g_.nearest_j(cy - size_y / 2));
  const int i1 = std::min(g_.nx - 1, g_.nearest_i(cx + size_x / 2));
  const int j1 = std::min(g_.ny - 1, g_.nearest_j(cy + size_y / 2));
  if (i1 - i0 < 1 || j1 - j0 < 1) {
    std::ostringstream s;
    s << "window centred at (" << cx << ", " << cy << ") does not overlap the map";
    throw InputError("<heightfield>", "crop", s.str());
  }
  GridGeometry g = g_;
  g.origin_x = g_.x_of(i0);
  g.origin_y = g_.y_of(j0);
  g.nx = i1 - i0 + 1;
  g.ny = j1 - j0 + 1;
  std::vector<double> h;
  h.reserve(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) h.push_back(at(i, j));
  return Heightfield(g, std::move(h));
}

Heightfield Heightfield::resampled(const GridGeometry& target) const {
  std::vector<double> h;
  h.reserve(static_cast<std::size_t>(target.nx) * target.ny);
  for (int j = 0; j < target.ny; ++j)
    for (int i = 0; i < target.nx; ++i) h.push_back(height(target.x_of(i), target.y_of(j)));
  return Heightfield(target, std::move(h));
}

}  // namespace capbench
