#pragma once
// A regular grid of terrain heights, immutable once built.
//
// Convention: sample (i, j) lies at (origin_x + i*resolution, origin_y + j*resolution),
// i along x in [0, nx), j along y in [0, ny); a sample is the centre of its cell.
// Heights between samples are bilinear. Gradients are central differences at the
// samples (one-sided at the border), bilinearly interpolated, so normals are
// continuous and exact on planes.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace capbench {

struct GridGeometry {
  double origin_x = 0.0;    // [m] x of sample (0, 0)
  double origin_y = 0.0;    // [m] y of sample (0, 0)
  double resolution = 0.1;  // [m] sample spacing
  int nx = 0;
  int ny = 0;

  double x_max() const { return origin_x + (nx - 1) * resolution; }
  double y_max() const { return origin_y + (ny - 1) * resolution; }
  double size_x() const { return (nx - 1) * resolution; }
  double size_y() const { return (ny - 1) * resolution; }
  double x_of(int i) const { return origin_x + i * resolution; }
  double y_of(int j) const { return origin_y + j * resolution; }
  // Nearest sample index (may be out of range): round_index((x - origin_x) / resolution).
  int nearest_i(double x) const { return round_index((x - origin_x) / resolution); }
  int nearest_j(double y) const { return round_index((y - origin_y) / resolution); }
  // static_cast<int>(std::lround(v)) for every v (halves away from zero), without the
  // libm call where the index is on a grid (0 <= v < 2^30): the integer part by
  // truncation, then the fraction, which is exact, decides. Grid lookups are hot in
  // every planner, and the answers stay the same to the bit.
  static int round_index(double v) {
    if (v >= 0.0 && v < 1073741824.0) {
      const long k = static_cast<long>(v);
      return static_cast<int>(v - static_cast<double>(k) >= 0.5 ? k + 1 : k);
    }
    return static_cast<int>(std::lround(v));
  }
  bool contains(double x, double y) const;
  bool operator==(const GridGeometry&) const = default;
};

class Heightfield {
 public:
  Heightfield() = default;
  // Throws InputError(source, "heights", ...) if the size does not match or a value is
  // not finite; `source` names the file or generator for the message.
  Heightfield(GridGeometry geometry, std::vector<double> heights, const std::string& source = "<heightfield>");
  // The same, with the samples an importer invented by filling holes (1 = filled): ground
  // nobody measured. An empty mask means none; otherwise it has nx * ny entries (else
  // InputError(source, "filled", ...)).
  Heightfield(GridGeometry geometry, std::vector<double> heights, std::vector<std::uint8_t> filled,
              const std::string& source = "<heightfield>");

  const GridGeometry& geometry() const { return g_; }
  int nx() const { return g_.nx; }
  int ny() const { return g_.ny; }
  double resolution() const { return g_.resolution; }
  bool empty() const { return h_.empty(); }
  bool contains(double x, double y) const { return g_.contains(x, y); }

  double at(int i, int j) const { return h_[static_cast<std::size_t>(j) * g_.nx + i]; }
  const std::vector<double>& data() const { return h_; }
  double z_min() const { return z_min_; }
  double z_max() const { return z_max_; }

  // Filled (extrapolated) samples; empty when all were measured or none were recorded.
  const std::vector<std::uint8_t>& filled_mask() const { return filled_; }
  bool filled(int i, int j) const { return !filled_.empty() && filled_[static_cast<std::size_t>(j) * g_.nx + i] != 0; }
  // Whether the sample nearest (x, y), clamped to the grid, was filled.
  bool filled_at(double x, double y) const;
  std::size_t filled_count() const;

  // Queries clamp (x, y) to the grid bounds.
  double height(double x, double y) const;
  Eigen::Vector2d gradient(double x, double y) const;  // (dz/dx, dz/dy)
  Eigen::Vector3d normal(double x, double y) const;    // unit, z > 0
  double slope_rad(double x, double y) const;          // atan(|gradient|)
  // Gradient at a sample by central differences (one-sided at the border).
  Eigen::Vector2d sample_gradient(int i, int j) const;

  // The samples of the axis-aligned window of size [size_x, size_y] centred at (cx, cy),
  // snapped to this grid and clipped to its bounds. Throws InputError if the window
  // does not overlap the grid.
  Heightfield crop(double cx, double cy, double size_x, double size_y) const;

  // Resample onto another geometry by bilinear interpolation (clamped at the border).
  Heightfield resampled(const GridGeometry& target) const;

 private:
  GridGeometry g_;
  std::vector<double> h_;
  std::vector<std::uint8_t> filled_;
  double z_min_ = 0.0, z_max_ = 0.0;
};

}  // namespace capbench
