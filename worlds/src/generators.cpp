#include "capbench/worlds/generators.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "capbench/worlds/rng.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

Eigen::Vector3d Surface::normal(double x, double y) const {
  const Eigen::Vector2d g = gradient(x, y);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

Heightfield sample_surface(const Surface& s, double size_x, double size_y, double resolution, double origin_x,
                           double origin_y) {
  GridGeometry g;
  g.origin_x = origin_x;
  g.origin_y = origin_y;
  g.resolution = resolution;
  g.nx = static_cast<int>(std::lround(size_x / resolution)) + 1;
  g.ny = static_cast<int>(std::lround(size_y / resolution)) + 1;
  std::vector<double> h(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = s.height(g.x_of(i), g.y_of(j));
  return Heightfield(g, std::move(h));
}

namespace {

constexpr double kDeg = M_PI / 180.0;

// Every sample sums all bumps, hills and mounds, and the placement loops try a multiple
// of each count: bounded, so that a count of 2e9 neither overflows nor runs for hours.
constexpr int kMaxFeatures = 1000;
constexpr int kMaxTrees = 10000;

void require_count(const YamlReader& r, const std::string& key, int v, int max) {
  if (v < 0 || v > max) r.fail(key, "= " + std::to_string(v) + ": must be in [0, " + std::to_string(max) + "]");
}

// The size and resolution of a generated grid, checked after the keys (an unknown key is
// reported first) and before anything is sampled: the one grid limit of every world
// (kMaxGridSamples), sides up to kMaxWorldSide and cells of at least kMinCellSize, so
// that a 175-byte file cannot ask for gigabytes.
void check_grid(const YamlReader& r, double sx, double sy, double res) {
  require_positive(r, "resolution", res);
  if (!(sx > 0) || !(sy > 0)) r.fail("size", "both sides must be > 0");
  std::ostringstream m;
  m.precision(6);
  if (!(sx <= kMaxWorldSide && sy <= kMaxWorldSide)) {
    m << "[" << sx << ", " << sy << "] m: each side must be at most " << kMaxWorldSide << " m";
    r.fail("size", m.str());
  }
  // Counted as doubles: at a cell of 1e-300 m the count does not fit an int.
  const double nx = std::round(sx / res) + 1, ny = std::round(sy / res) + 1;
  if (!(nx * ny <= kMaxGridSamples)) {
    m << "[" << sx << ", " << sy << "] m at resolution " << res << " m gives " << nx << " and " << ny
      << " samples per side (" << nx * ny << " in all), more than the " << kMaxGridSamples << " any grid may have";
    r.fail("size", m.str());
  }
  if (!(res >= kMinCellSize)) {
    m << "= " << res << " m: must be at least " << kMinCellSize << " m";
    r.fail("resolution", m.str());
  }
  if (sx < 2 * res || sy < 2 * res) r.fail("size", "must span at least two samples");
}

// ---- Analytic surfaces -------------------------------------------------------

class Plane final : public Surface {
 public:
  // slope_azimuth: direction of steepest ascent, counter-clockwise from +x.
  Plane(double slope_rad, double azimuth_rad, double cx, double cy, double z0)
      : gx_(std::tan(slope_rad) * std::cos(azimuth_rad)), gy_(std::tan(slope_rad) * std::sin(azimuth_rad)),
        cx_(cx), cy_(cy), z0_(z0) {}
  double height(double x, double y) const override { return z0_ + gx_ * (x - cx_) + gy_ * (y - cy_); }
  Eigen::Vector2d gradient(double, double) const override { return {gx_, gy_}; }

 private:
  double gx_, gy_, cx_, cy_, z0_;
};

class Sine final : public Surface {
 public:
  Sine(double amplitude, double wavelength, double direction_rad)
      : a_(amplitude), k_(2 * M_PI / wavelength), ux_(std::cos(direction_rad)), uy_(std::sin(direction_rad)) {}
  double height(double x, double y) const override { return a_ * std::sin(k_ * (ux_ * x + uy_ * y)); }
  Eigen::Vector2d gradient(double x, double y) const override {
    const double c = a_ * k_ * std::cos(k_ * (ux_ * x + uy_ * y));
    return {c * ux_, c * uy_};
  }

 private:
  double a_, k_, ux_, uy_;
};

class GaussianHill final : public Surface {
 public:
  GaussianHill(double height, double sigma, double cx, double cy) : h_(height), s_(sigma), cx_(cx), cy_(cy) {}
  double height(double x, double y) const override {
    const double dx = x - cx_, dy = y - cy_;
    return h_ * std::exp(-(dx * dx + dy * dy) / (2 * s_ * s_));
  }
  Eigen::Vector2d gradient(double x, double y) const override {
    const double dx = x - cx_, dy = y - cy_;
    const double z = height(x, y);
    return {-z * dx / (s_ * s_), -z * dy / (s_ * s_)};
  }

 private:
  double h_, s_, cx_, cy_;
};

class Saddle final : public Surface {
 public:
  Saddle(double curvature, double cx, double cy) : k_(curvature), cx_(cx), cy_(cy) {}
  double height(double x, double y) const override {
    const double dx = x - cx_, dy = y - cy_;
    return k_ * (dx * dx - dy * dy);
  }
  Eigen::Vector2d gradient(double x, double y) const override { return {2 * k_ * (x - cx_), -2 * k_ * (y - cy_)}; }

 private:
  double k_, cx_, cy_;
};

// ---- Deterministic scene building blocks (arithmetic and sqrt only) -----------

// Compactly supported smooth bump (1 - (r/R)^2)^3; peak slope 1.717 * height / R.
double bump(double dx, double dy, double radius) {
  const double u2 = (dx * dx + dy * dy) / (radius * radius);
  if (u2 >= 1.0) return 0.0;
  const double t = 1.0 - u2;
  return t * t * t;
}

double dist(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

double quintic(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Value noise on a lattice of spacing `wavelength`, in [-1, 1].
double value_noise(double x, double y, double wavelength, std::uint64_t seed) {
  const double u = x / wavelength, v = y / wavelength;
  const double fu = std::floor(u), fv = std::floor(v);
  const auto i = static_cast<std::int64_t>(fu), j = static_cast<std::int64_t>(fv);
  const double tx = quintic(u - fu), ty = quintic(v - fv);
  const double a = lattice_hash(i, j, seed), b = lattice_hash(i + 1, j, seed);
  const double c = lattice_hash(i, j + 1, seed), d = lattice_hash(i + 1, j + 1, seed);
  const double val = (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
  return 2.0 * val - 1.0;
}

// Fractal sum of value noise: `octaves` layers, each half the wavelength and amplitude.
double fbm(double x, double y, double wavelength, int octaves, std::uint64_t seed) {
  double sum = 0.0, amp = 1.0, norm = 0.0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x, y, wavelength, Rng::mix(seed, static_cast<std::uint64_t>(o)));
    norm += amp;
    amp *= 0.5;
    wavelength *= 0.5;
  }
  return sum / norm;
}

// Profile of a flat-topped hill flank: 1 at t <= 0, 0 at t >= 1, with a slope that
// ramps in and out over the first and last quarter (peak slope 4/3 of the mean).
double flank(double t) {
  if (t <= 0.0) return 1.0;
  if (t >= 1.0) return 0.0;
  constexpr double a = 0.25, m = 1.0 / (1.0 - a);
  double s;
  if (t < a) s = m * t * t / (2 * a);
  else if (t <= 1 - a) s = m * (a / 2 + (t - a));
  else {
    const double q = 1.0 - t;
    s = 1.0 - m * q * q / (2 * a);
  }
  return 1.0 - s;
}

Heightfield sample_fn(const std::function<double(double, double)>& f, double sx, double sy, double res,
                      const std::string& name) {
  GridGeometry g;
  g.resolution = res;
  g.nx = static_cast<int>(std::lround(sx / res)) + 1;
  g.ny = static_cast<int>(std::lround(sy / res)) + 1;
  std::vector<double> h(static_cast<std::size_t>(g.nx) * g.ny);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) h[static_cast<std::size_t>(j) * g.nx + i] = f(g.x_of(i), g.y_of(j));
  return Heightfield(g, std::move(h), name);
}

// ---- hilliness -----------------------------------------------------------------
// A flat-topped hill whose flanks are steep (> 40 deg) towards the start and gentle
// (< 20 deg) on a ramp that winds up from the south; between them, flanks of 25-40
// deg where safety depends on the heading. Around it: rolling hills, bumps, potholes
// and fine roughness, all from the seed.
struct HillinessParams {
  double hill_x = 24.0, hill_y = 20.0;  // [m] centre of the hill top (the default goal)
  double hill_height = 3.0;             // [m]
  double top_radius = 2.5;              // [m] flat top
  double steep_span = 2.6;              // [m] horizontal run of the steepest flank
  double gentle_span = 13.5;            // [m] horizontal run of the ramp
  double ramp_azimuth_deg = -95.0;      // direction (from the hill centre) of the ramp
  int ramp_sharpness = 4;                // integer exponent of the azimuth blend
  int rolling_hills = 7;
  double rolling_height = 0.9;          // [m] max
  int bumps = 60;
  double bump_height = 0.14;            // [m]
  int potholes = 35;
  double pothole_depth = 0.12;          // [m]
  double roughness = 0.025;              // [m] amplitude of fine noise
};

struct BumpSpec {
  double x, y, r, h;
};

// The bumps that can reach the row at y, in their original order. bump() is exactly zero
// where |dy| >= r (its u2 is at least dy^2/r^2), so summing only these gives heights bit
// for bit equal to summing all of them, at a cost per sample that does not grow with
// the number of bumps in the scene (1000 of each on a large grid took minutes).
class BumpRows {
 public:
  explicit BumpRows(std::vector<BumpSpec> all) : all_(std::move(all)) {}
  // Indices into all(); recomputed when y changes (samples come row by row).
  const std::vector<std::size_t>& near(double y) const {
    if (!(y == y_)) {
      y_ = y;
      near_.clear();
      for (std::size_t k = 0; k < all_.size(); ++k) {
        const double dy = y - all_[k].y;
        if ((dy * dy) / (all_[k].r * all_[k].r) < 1.0) near_.push_back(k);
      }
    }
    return near_;
  }
  const BumpSpec& operator[](std::size_t k) const { return all_[k]; }

 private:
  std::vector<BumpSpec> all_;
  mutable double y_ = std::numeric_limits<double>::quiet_NaN();
  mutable std::vector<std::size_t> near_;
};

// sign * the sum of h * bump over the bumps near (x, y), added to z in their order.
double add_bumps(double z, const BumpRows& rows, double x, double y, double sign) {
  for (const std::size_t k : rows.near(y)) {
    const BumpSpec& b = rows[k];
    if (sign > 0) z += b.h * bump(x - b.x, y - b.y, b.r);
    else z -= b.h * bump(x - b.x, y - b.y, b.r);
  }
  return z;
}

GeneratedTerrain make_hilliness(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  HillinessParams p;
  p.hill_x = r.get_double("hill_x", p.hill_x);
  p.hill_y = r.get_double("hill_y", p.hill_y);
  p.hill_height = r.get_double("hill_height", p.hill_height);
  p.top_radius = r.get_double("top_radius", p.top_radius);
  p.steep_span = r.get_double("steep_span", p.steep_span);
  p.gentle_span = r.get_double("gentle_span", p.gentle_span);
  p.ramp_azimuth_deg = r.get_double("ramp_azimuth_deg", p.ramp_azimuth_deg);
  p.ramp_sharpness = r.get_int("ramp_sharpness", p.ramp_sharpness);
  p.rolling_hills = r.get_int("rolling_hills", p.rolling_hills);
  p.rolling_height = r.get_double("rolling_height", p.rolling_height);
  p.bumps = r.get_int("bumps", p.bumps);
  p.bump_height = r.get_double("bump_height", p.bump_height);
  p.potholes = r.get_int("potholes", p.potholes);
  p.pothole_depth = r.get_double("pothole_depth", p.pothole_depth);
  p.roughness = r.get_double("roughness", p.roughness);
  require_positive(r, "hill_height", p.hill_height);
  require_positive(r, "top_radius", p.top_radius);
  require_positive(r, "steep_span", p.steep_span);
  require_positive(r, "gentle_span", p.gentle_span);
  if (p.ramp_sharpness < 1 || p.ramp_sharpness > 64) r.fail("ramp_sharpness", "must be in [1, 64]");
  for (const char* k : {"rolling_hills", "bumps", "potholes"}) require_count(r, k, r.get_int(k, 0), kMaxFeatures);

  Rng rng(Rng::mix(seed, 0x68696c6cull));
  const double ux = std::cos(p.ramp_azimuth_deg * kDeg), uy = std::sin(p.ramp_azimuth_deg * kDeg);
  // Keep the features off the hill itself and its ramp, so the designed slopes hold.
  const double hill_reach = p.top_radius + p.gentle_span;
  auto near_hill = [&](double x, double y, double margin) {
    const double dx = x - p.hill_x, dy = y - p.hill_y;
    return std::sqrt(dx * dx + dy * dy) < p.top_radius + p.steep_span + margin ||
           (dx * ux + dy * uy > 0 && std::sqrt(dx * dx + dy * dy) < hill_reach + margin);
  };
  std::vector<BumpSpec> hills, bumps, holes;
  for (int k = 0, tries = 0; k < p.rolling_hills && tries < 1000; ++tries) {
    const double x = rng.uniform(0, sx), y = rng.uniform(0, sy), rad = rng.uniform(5.0, 8.0);
    if (near_hill(x, y, rad * 0.5)) continue;
    hills.push_back({x, y, rad, rng.uniform(0.4, 1.0) * p.rolling_height});
    ++k;
  }
  auto scatter = [&](int n, double rmin, double rmax, double hmag, std::vector<BumpSpec>& out) {
    for (int k = 0, tries = 0; k < n && tries < 20 * n + 100; ++tries) {
      const double x = rng.uniform(1, sx - 1), y = rng.uniform(1, sy - 1), rad = rng.uniform(rmin, rmax);
      if (near_hill(x, y, 0.5)) continue;
      out.push_back({x, y, rad, rng.uniform(0.6, 1.0) * hmag});
      ++k;
    }
  };
  scatter(p.bumps, 0.6, 1.1, p.bump_height, bumps);
  scatter(p.potholes, 0.5, 0.9, p.pothole_depth, holes);
  const std::uint64_t noise_seed = Rng::mix(seed, 0x726f756768ull);

  const BumpRows hill_rows(hills), bump_rows(bumps), hole_rows(holes);
  auto f = [=](double x, double y) {
    const double dx = x - p.hill_x, dy = y - p.hill_y;
    const double rr = std::sqrt(dx * dx + dy * dy);
    // Blend of the flank's horizontal run by azimuth: cos(phi - ramp) = (d . u) / |d|.
    const double c = rr > 1e-9 ? (dx * ux + dy * uy) / rr : 1.0;
    const double w1 = 0.5 * (1.0 + c);
    double w = 1.0;
    for (int e = 0; e < p.ramp_sharpness; ++e) w *= w1;
    const double span = p.steep_span + (p.gentle_span - p.steep_span) * w;
    double z = p.hill_height * flank((rr - p.top_radius) / span);
    z = add_bumps(z, hill_rows, x, y, +1);
    z = add_bumps(z, bump_rows, x, y, +1);
    z = add_bumps(z, hole_rows, x, y, -1);
    z += p.roughness * fbm(x, y, 1.6, 2, noise_seed);
    return z;
  };
  GeneratedTerrain out;
  r.finish();  // an unknown key is reported before the (possibly huge) sampling
  check_grid(r, sx, sy, res);
  out.ground = sample_fn(f, sx, sy, res, r.file());
  return out;
}

// ---- forest -------------------------------------------------------------------
// Undulating ground (slopes up to about 25 deg), a few steep mounds, and trees
// scattered with a minimum spacing, plus rows of trees across the tasks' straight
// lines so the robot has to weave.
GeneratedTerrain make_forest(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  const double undulation = r.get_double("undulation", 0.9);       // [m] amplitude
  const double wavelength = r.get_double("wavelength", 9.0);       // [m]
  const int mounds = r.get_int("mounds", 4);
  const double mound_height = r.get_double("mound_height", 0.8);   // [m]
  const int trees = r.get_int("trees", 40);
  const double tree_spacing = r.get_double("tree_spacing", 2.3);   // [m] min between trunks
  const double clear_radius = r.get_double("clear_radius", 1.5);   // [m] kept free around keep_clear points
  require_non_negative(r, "undulation", undulation);
  require_positive(r, "wavelength", wavelength);
  require_positive(r, "tree_spacing", tree_spacing);
  require_count(r, "mounds", mounds, kMaxFeatures);
  require_count(r, "trees", trees, kMaxTrees);
  std::vector<std::array<double, 2>> keep_clear;
  if (r.has("keep_clear")) {
    const YAML::Node n = r.node()["keep_clear"];
    r.mark_used("keep_clear");
    if (!n.IsSequence()) r.fail("keep_clear", "expected a list of [x, y]");
    for (std::size_t k = 0; k < n.size(); ++k) {
      if (!n[k].IsSequence() || n[k].size() != 2) r.fail("keep_clear", "expected a list of [x, y]");
      try {
        keep_clear.push_back({n[k][0].as<double>(), n[k][1].as<double>()});
      } catch (const YAML::Exception&) {
        r.fail("keep_clear", "expected numbers");
      }
    }
  }
  // Fixed tree positions given in the file (rows across the straight lines).
  std::vector<std::array<double, 2>> fixed;
  if (r.has("tree_rows")) {
    for (const auto& row : r.children("tree_rows")) {
      const auto a = row.get_doubles("from", 2, 2);
      const auto b = row.get_doubles("to", 2, 2);
      const int n = row.get_int("count");
      if (n < 1 || n > kMaxTrees - static_cast<int>(fixed.size()))
        row.fail("count", "must be >= 1, with at most " + std::to_string(kMaxTrees) + " trees in all rows");
      row.finish();
      for (int k = 0; k < n; ++k) {
        const double t = n == 1 ? 0.5 : double(k) / (n - 1);
        fixed.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
      }
    }
  } else {
    r.mark_used("tree_rows");
  }

  Rng rng(Rng::mix(seed, 0x666f72657374ull));
  std::vector<BumpSpec> mound_specs;
  for (int k = 0; k < mounds; ++k) {
    mound_specs.push_back({rng.uniform(3, sx - 3), rng.uniform(3, sy - 3), rng.uniform(1.6, 2.2),
                           rng.uniform(0.7, 1.0) * mound_height});
  }
  const std::uint64_t ns = Rng::mix(seed, 0x67726f756e64ull);
  const BumpRows mound_rows(mound_specs);
  auto f = [=](double x, double y) {
    return add_bumps(undulation * fbm(x, y, wavelength, 3, ns), mound_rows, x, y, +1);
  };
  GeneratedTerrain out;
  r.finish();  // before sampling, as above
  check_grid(r, sx, sy, res);
  out.ground = sample_fn(f, sx, sy, res, r.file());

  auto free_of = [&](double x, double y, double spacing) {
    for (const auto& c : keep_clear)
      if (dist(x - c[0], y - c[1]) < clear_radius) return false;
    for (const auto& t : out.trees)
      if (dist(x - t.x, y - t.y) < spacing) return false;
    return true;
  };
  for (const auto& p : fixed) {
    if (!free_of(p[0], p[1], 0.0)) continue;
    Tree t;
    t.x = p[0];
    t.y = p[1];
    t.radius = rng.uniform(0.15, 0.28);
    t.height = rng.uniform(4.0, 8.0);
    out.trees.push_back(t);
  }
  for (int tries = 0; static_cast<int>(out.trees.size()) < trees + static_cast<int>(fixed.size()) && tries < 20000;
       ++tries) {
    const double x = rng.uniform(1.0, sx - 1.0), y = rng.uniform(1.0, sy - 1.0);
    if (!free_of(x, y, tree_spacing)) continue;
    Tree t;
    t.x = x;
    t.y = y;
    t.radius = rng.uniform(0.12, 0.3);
    t.height = rng.uniform(4.0, 9.0);
    out.trees.push_back(t);
  }
  return out;
}

// ---- craters, ridges, terraces (the suite's families) --------------------------
// Each is a designed feature field on undulating ground: parameters that set its
// difficulty, a closed-form profile per feature (arithmetic and sqrt only, as above),
// and the seed for placement and noise. `undulation` [m] and `roughness` [m] add fbm
// of wavelength `wavelength` [m] and 0.5 m; both 0 leave the designed profile alone.

// The fbm ground shared by the three families.
struct Ground {
  double undulation = 0.3, wavelength = 8.0, roughness = 0.02;
  std::uint64_t seed = 0;
  double at(double x, double y) const {
    double z = 0.0;
    if (undulation > 0.0) z += undulation * fbm(x, y, wavelength, 3, seed);
    if (roughness > 0.0) z += roughness * fbm(x, y, 0.5, 2, Rng::mix(seed, 0x726f756768ull));
    return z;
  }
};

Ground read_ground(const YamlReader& r, std::uint64_t seed) {
  Ground g;
  g.undulation = r.get_double("undulation", g.undulation);
  g.wavelength = r.get_double("wavelength", g.wavelength);
  g.roughness = r.get_double("roughness", g.roughness);
  if (!(g.undulation >= 0.0)) r.fail("undulation", "must be >= 0");
  if (!(g.roughness >= 0.0)) r.fail("roughness", "must be >= 0");
  require_positive(r, "wavelength", g.wavelength);
  g.seed = Rng::mix(seed, 0x67726f756e64ull);
  return g;
}

// A crater of depth d and radius R: the parabolic bowl -d (1 - u^2), u = r / R, whose
// wall reaches the slope 2 d / R at the lip, and a rim of height h, h (1 - ((u - 1) / w)^2)^3
// for |u - 1| < w (w = rim_width / R). Potholes are small craters without a rim.
double crater(double dx, double dy, double radius, double depth, double rim, double rim_w) {
  const double u2 = (dx * dx + dy * dy) / (radius * radius);
  double z = u2 < 1.0 ? -depth * (1.0 - u2) : 0.0;
  if (rim > 0.0) {
    const double q = (std::sqrt(u2) - 1.0) / rim_w;
    if (q * q < 1.0) {
      const double t = 1.0 - q * q;
      z += rim * t * t * t;
    }
  }
  return z;
}

struct CraterSpec {
  double x, y, radius, depth, rim;
};

GeneratedTerrain make_craters(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  const int count = r.get_int("craters", 6);
  std::vector<double> radius = {1.5, 3.0};  // [min, max] m
  if (r.has("crater_radius")) radius = r.get_doubles("crater_radius", 2, 2);
  else r.mark_used("crater_radius");
  const double depth = r.get_double("crater_depth", 0.6);
  const double rim = r.get_double("rim_height", 0.2);
  const double rim_width = r.get_double("rim_width", 0.8);
  const int potholes = r.get_int("potholes", 30);
  const double pothole_depth = r.get_double("pothole_depth", 0.12);
  const double pothole_radius = r.get_double("pothole_radius", 0.4);
  const Ground ground = read_ground(r, seed);
  require_count(r, "craters", count, kMaxFeatures);
  require_count(r, "potholes", potholes, kMaxFeatures);
  if (!(radius[0] > 0.0 && radius[1] >= radius[0])) r.fail("crater_radius", "must be [min, max] with 0 < min <= max");
  if (!(depth >= 0.0)) r.fail("crater_depth", "must be >= 0");
  if (!(rim >= 0.0)) r.fail("rim_height", "must be >= 0");
  require_positive(r, "rim_width", rim_width);
  if (!(pothole_depth >= 0.0)) r.fail("pothole_depth", "must be >= 0");
  require_positive(r, "pothole_radius", pothole_radius);
  r.finish();
  check_grid(r, sx, sy, res);

  // Craters apart from each other (their rims do not overlap), potholes anywhere.
  Rng rng(Rng::mix(seed, 0x637261746572ull));
  std::vector<CraterSpec> craters;
  for (int tries = 0; static_cast<int>(craters.size()) < count && tries < 20 * (count + 1); ++tries) {
    const double rad = rng.uniform(radius[0], radius[1]);
    const double reach = rad + rim_width;
    if (2 * reach >= std::min(sx, sy)) continue;
    const double x = rng.uniform(reach, sx - reach), y = rng.uniform(reach, sy - reach);
    bool apart = true;
    for (const CraterSpec& c : craters)
      if (dist(x - c.x, y - c.y) < reach + c.radius + rim_width) apart = false;
    if (apart) craters.push_back({x, y, rad, depth * rng.uniform(0.7, 1.0), rim});
  }
  std::vector<BumpSpec> holes;
  for (int k = 0; k < potholes; ++k)
    holes.push_back({rng.uniform(0, sx), rng.uniform(0, sy), pothole_radius * rng.uniform(0.6, 1.4),
                     pothole_depth * rng.uniform(0.5, 1.0)});
  const BumpRows hole_rows(holes);
  // The craters that can reach a row (BumpRows on their reach), so that a sample costs
  // the same however many craters the scene has.
  std::vector<BumpSpec> reach_specs;
  for (const CraterSpec& c : craters) reach_specs.push_back({c.x, c.y, c.radius + rim_width, 0.0});
  const BumpRows crater_rows(reach_specs);
  auto f = [&](double x, double y) {
    double z = ground.at(x, y);
    for (const std::size_t k : crater_rows.near(y)) {
      const CraterSpec& c = craters[k];
      const double dx = x - c.x, dy = y - c.y, reach = c.radius + rim_width;
      if (dx * dx + dy * dy < reach * reach) z += crater(dx, dy, c.radius, c.depth, c.rim, rim_width / c.radius);
    }
    return add_bumps(z, hole_rows, x, y, -1);
  };
  GeneratedTerrain out;
  out.ground = sample_fn(f, sx, sy, res, r.file());
  return out;
}

// Ridges across the x axis (crests along y) every `ridge_spacing` [m], each of height
// H and half-width b with flank() profiles (steepest slope 4/3 H / b); between two
// ridges a ravine of depth `ravine_depth`, the same profile downwards. Every ridge has
// `passes` notches (at random y) of width `pass_width` [m] that lower its crest by
// `pass_depth` (a fraction of H): the narrow passes.
GeneratedTerrain make_ridges(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  const double spacing = r.get_double("ridge_spacing", 6.0);
  const double height = r.get_double("ridge_height", 1.2);
  const double half = r.get_double("ridge_half_width", 1.8);
  const double ravine = r.get_double("ravine_depth", 0.4);
  const int passes = r.get_int("passes", 1);
  const double pass_width = r.get_double("pass_width", 1.6);
  const double pass_depth = r.get_double("pass_depth", 0.85);
  const double first = r.get_double("first_ridge_x", spacing / 2);
  const Ground ground = read_ground(r, seed);
  if (!(spacing >= 2 * res)) r.fail("ridge_spacing", "must be at least two cells (2 x resolution)");
  if (!(height >= 0.0)) r.fail("ridge_height", "must be >= 0");
  require_positive(r, "ridge_half_width", half);
  if (!(2 * half <= spacing)) r.fail("ridge_half_width", "must be at most half of ridge_spacing");
  if (!(ravine >= 0.0)) r.fail("ravine_depth", "must be >= 0");
  require_count(r, "passes", passes, 100);
  require_positive(r, "pass_width", pass_width);
  if (!(pass_depth >= 0.0 && pass_depth <= 1.0)) r.fail("pass_depth", "must be in [0, 1]");
  r.finish();
  check_grid(r, sx, sy, res);

  Rng rng(Rng::mix(seed, 0x7269646765ull));
  const int ridges = static_cast<int>(std::floor((sx - first) / spacing)) + 1;
  std::vector<std::vector<double>> pass_y(static_cast<std::size_t>(std::max(ridges, 0)));
  for (auto& ys : pass_y)
    for (int k = 0; k < passes; ++k) ys.push_back(rng.uniform(pass_width, sy - pass_width));
  auto f = [&](double x, double y) {
    double z = ground.at(x, y);
    // The nearest crest and the nearest ravine floor (half-way between crests).
    const double rel = (x - first) / spacing;
    const long k = std::lround(rel);
    const double dc = std::fabs(x - (first + k * spacing));
    if (k >= 0 && k < ridges && dc < half) {
      double crest = height;
      for (double py : pass_y[static_cast<std::size_t>(k)]) {
        const double t = std::fabs(y - py) / (pass_width / 2);
        if (t < 2.0) crest -= pass_depth * height * flank(t - 1.0);  // flat notch of pass_width, then its flanks
      }
      crest = std::max(crest, (1.0 - pass_depth) * height);  // overlapping passes cut no deeper
      z += crest * flank(dc / half);
    }
    const double floor_rel = rel - 0.5;
    const long m = std::lround(floor_rel);
    const double dr = std::fabs(x - (first + (m + 0.5) * spacing));
    const double ravine_half = spacing / 2 - half;
    if (ravine > 0.0 && ravine_half > 0.0 && dr < ravine_half) z -= ravine * flank(dr / ravine_half);
    return z;
  };
  GeneratedTerrain out;
  out.ground = sample_fn(f, sx, sy, res, r.file());
  return out;
}

// Terraces along x: level treads `terrace_width` [m] wide, each `step_height` [m]
// above the one before, joined by a face of horizontal run `step_run` [m] with the
// quintic profile (steepest slope 15/8 step_height / step_run, mid-face); `jitter`
// moves each face by up to that fraction of the tread at random, so treads differ.
GeneratedTerrain make_terraces(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  const double width = r.get_double("terrace_width", 3.0);
  const double step = r.get_double("step_height", 0.3);
  const double run = r.get_double("step_run", 0.4);
  const double jitter = r.get_double("jitter", 0.2);
  const Ground ground = read_ground(r, seed);
  if (!(width >= res)) r.fail("terrace_width", "must be at least one cell (the resolution)");
  if (!(step >= 0.0)) r.fail("step_height", "must be >= 0");
  require_positive(r, "step_run", run);
  if (!(run < width)) r.fail("step_run", "must be less than terrace_width");
  if (!(jitter >= 0.0 && jitter < 0.5)) r.fail("jitter", "must be in [0, 0.5)");
  r.finish();
  check_grid(r, sx, sy, res);

  Rng rng(Rng::mix(seed, 0x746572726163ull));
  // Face k starts at k * width + offset_k (offsets keep the faces in order).
  std::vector<double> face;
  for (int k = 1; k * width < sx + width; ++k) face.push_back(k * width + jitter * width * (2.0 * rng.uniform(0, 1) - 1.0));
  auto f = [&](double x, double y) {
    // Faces are in increasing order: those ending at or before x add a whole step, those
    // begun before x a part of one.
    const auto done = std::upper_bound(face.begin(), face.end(), x - run);
    double z = ground.at(x, y) + step * static_cast<double>(done - face.begin());
    for (auto it = done; it != face.end() && *it < x; ++it) z += step * quintic((x - *it) / run);
    return z;
  };
  GeneratedTerrain out;
  out.ground = sample_fn(f, sx, sy, res, r.file());
  return out;
}

}  // namespace

std::vector<std::string> generator_names() {
  return {"plane", "sine", "gaussian_hill", "saddle", "hilliness", "forest", "craters", "ridges", "terraces", "mixture"};
}

namespace {

GeneratedTerrain generate_named(const YamlReader& r, const std::string& gen, double sx, double sy, double res,
                                std::uint64_t seed);

// A mixture: the sum of its components' heights (each scaled by its `height_scale`) and
// the union of their trees, every component on the mixture's grid with a seed derived
// from the mixture's and its index. Components are any other generator; each keeps its
// own keys (so two with fbm ground add two undulations: set one's to 0).
GeneratedTerrain make_mixture(const YamlReader& r, double sx, double sy, double res, std::uint64_t seed) {
  const std::vector<YamlReader> parts = r.children("components");
  if (parts.empty()) r.fail("components", "a mixture needs at least one component");
  if (parts.size() > 8) r.fail("components", "at most 8 components");
  r.finish();
  check_grid(r, sx, sy, res);
  GeneratedTerrain out;
  std::vector<double> sum;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const YamlReader& c = parts[k];
    for (const char* own : {"size", "resolution", "seed"})
      if (c.has(own)) c.fail(own, "is the mixture's (set it once, beside 'components')");
    const std::string gen = c.get_string("generator");
    if (gen == "mixture") c.fail("generator", "a mixture cannot contain a mixture");
    const double scale = c.get_double("height_scale", 1.0);
    if (!(scale >= 0.0 && scale <= 10.0)) c.fail("height_scale", "must be in [0, 10]");
    GeneratedTerrain part = generate_named(c, gen, sx, sy, res, Rng::mix(seed, 0x6d6978ull + k));
    const std::vector<double>& h = part.ground.data();
    if (sum.empty()) sum.assign(h.size(), 0.0);
    for (std::size_t i = 0; i < h.size(); ++i) sum[i] += scale * h[i];
    for (Tree& t : part.trees) out.trees.push_back(std::move(t));
    if (k + 1 == parts.size()) out.ground = Heightfield(part.ground.geometry(), std::move(sum), r.file());
  }
  return out;
}

GeneratedTerrain generate_named(const YamlReader& r, const std::string& gen, double sx, double sy, double res,
                                std::uint64_t seed) {
  const double cx = sx / 2, cy = sy / 2;
  GeneratedTerrain out;
  std::shared_ptr<const Surface> surface;
  if (gen == "plane") {
    const double slope = r.get_double("slope_deg", 0.0);
    if (!(slope >= 0.0 && slope < 89.0)) r.fail("slope_deg", "must be in [0, 89)");
    surface = std::make_shared<Plane>(slope * kDeg, r.get_double("slope_azimuth_deg", 0.0) * kDeg, cx, cy,
                                      r.get_double("z0", 0.0));
  } else if (gen == "sine") {
    const double wl = r.get_double("wavelength", 4.0);
    require_positive(r, "wavelength", wl);
    surface = std::make_shared<Sine>(r.get_double("amplitude", 0.3), wl, r.get_double("direction_deg", 0.0) * kDeg);
  } else if (gen == "gaussian_hill") {
    const double sigma = r.get_double("sigma", 2.0);
    require_positive(r, "sigma", sigma);
    std::vector<double> c = {cx, cy};
    if (r.has("center")) c = r.get_doubles("center", 2, 2);
    else r.mark_used("center");
    surface = std::make_shared<GaussianHill>(r.get_double("height", 1.0), sigma, c[0], c[1]);
  } else if (gen == "saddle") {
    surface = std::make_shared<Saddle>(r.get_double("curvature", 0.05), cx, cy);
  } else if (gen == "hilliness") {
    out = make_hilliness(r, sx, sy, res, seed);
  } else if (gen == "forest") {
    out = make_forest(r, sx, sy, res, seed);
  } else if (gen == "craters") {
    out = make_craters(r, sx, sy, res, seed);
  } else if (gen == "ridges") {
    out = make_ridges(r, sx, sy, res, seed);
  } else if (gen == "terraces") {
    out = make_terraces(r, sx, sy, res, seed);
  } else if (gen == "mixture") {
    out = make_mixture(r, sx, sy, res, seed);
  } else {
    std::string known;
    for (const auto& n : generator_names()) known += (known.empty() ? "" : ", ") + n;
    r.fail("generator", "unknown generator '" + excerpt(gen) + "' (known: " + known + ")");
  }
  if (surface) {
    out.surface = surface;
    r.finish();  // every key is read: report an unknown one before sampling
    check_grid(r, sx, sy, res);
    out.ground = sample_surface(*surface, sx, sy, res);
  }
  return out;
}

}  // namespace

GeneratedTerrain generate_terrain(const YamlReader& r) {
  const std::string gen = r.get_string("generator");
  const auto size = r.get_doubles("size", 2, 2);
  const double res = r.get_double("resolution", 0.1);
  require_positive(r, "resolution", res);
  if (!(size[0] > 0) || !(size[1] > 0)) r.fail("size", "both sides must be > 0");
  const std::uint64_t seed = r.get_u64("seed", 1);
  return generate_named(r, gen, size[0], size[1], res, seed);
}

}  // namespace capbench
