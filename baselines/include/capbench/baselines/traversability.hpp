#pragma once
// PUTN's traversability of a spot on the ground and its edge cost (Jian et al.,
// "PUTN: A Plane-fitting based Uneven Terrain Navigation Framework", IROS 2022; code
// putn_planning/src/PUTN_classes.cpp, Plane::Plane).
//
// Around the grid sample nearest the query point (PUTN rounds its ball centre to the
// voxel grid too), the surface samples of a square window whose height lies within
// `vertical_band_m` of the centre's are fitted with a plane by SVD. Three indicators,
// combined linearly and clipped to 1:
//   slope     = angle of the plane normal from +z [deg]
//   flatness  = sum of (n . (p - c))^4 over the points / (1 + number of points) [m^4]
//   sparsity  = from the ratio r of empty window columns (no surface sample in the
//               band, an obstacle cell, or off the map): 1 above ratio_max; between
//               ratio_min and ratio_max the ramp (r - ratio_min) / (ratio_max - ratio_min)
//               where the spread test lets it through (below); 0 otherwise
//   tau       = min(1, w_total * (w_flatness * flatness + w_slope * slope + w_sparsity * sparsity))
// tau is a COST: 0 is flat open ground, 1 untraversable.
//
// Window: PUTN takes int(radius / resolution) cells each side with the resolution a
// float, so its 0.5 m radius at 0.1 m gives 4 cells (0.1f is slightly above 0.1);
// window_rounding = truncate does the same, round takes the nearest count (5).
//
// Spread test (PUTN's conv_thre; spread_test = putn): the ramp applies only where
// 1 / S > conv_threshold, with S what PUTN's expression evaluates to. PUTN builds a
// 2 x m matrix of the empty columns' window indices (i along x, j along y, in its loop
// order: i, then j), subtracts from each COLUMN its own mean, and takes
// cov(0,0) * trace(cov) of the resulting m x m matrix; with d_k = i_k - j_k that is
//   S = d_0^2 * sum_k d_k^2 / 16   [cells^4]
// (d_0 of the first empty column in that order; S = 0, so the test passes, when that
// column lies on the window's diagonal). Presumably a test of how clustered the holes
// are was meant; this is the rule PUTN's code applies. spread_test = none: the ramp
// applies wherever the ratio is in the band (capbench's earlier rule, which also lets
// r = ratio_max through as 1, where PUTN's strict test gives 0).
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

enum class WindowRounding { kTruncate, kRound };
const std::vector<std::pair<WindowRounding, std::string>>& window_rounding_names();  // "truncate", "round"

enum class SpreadTest { kPutn, kNone };
const std::vector<std::pair<SpreadTest, std::string>>& spread_test_names();  // "putn", "none"

// Defaults: PUTN's simulation config (putn_planning/config/for_simulation/map1.yaml,
// the scene simulation.launch starts by default).
struct TraversabilityConfig {
  double fit_radius_m = 0.5;     // [m] PUTN's radius_fit_plane: half-width of the fit window
  WindowRounding window_rounding = WindowRounding::kTruncate;
  double vertical_band_m = 0.3;  // [m] PUTN collects points within +-3 voxels of 0.1 m
  double w_total = 1.0;          // PUTN's w_fit_plane
  double w_flatness = 1000.0;    // [1/m^4]
  // [1/deg] PUTN's w_slope: tau reaches 1 on slope alone at 10 deg. (capbench's earlier
  // 1/35 reaches it at 35 deg, the Scout's static pitch tip-over angle, and so keeps
  // grading the hilliness ramp, up to 20 deg, below its 40+ deg faces.)
  double w_slope_per_deg = 0.1;
  double w_sparsity = 1.0;
  double ratio_min = 0.02;       // empty-column ratio where sparsity starts
  double ratio_max = 0.05;       // empty-column ratio where sparsity is 1
  SpreadTest spread_test = SpreadTest::kPutn;
  double conv_threshold = 0.1152;  // [1/cells^4] PUTN's conv_thre (see the top of this file)

  // Every field above, once (settings.hpp); PF-RRT* nests them as "traversability.<key>".
  void fields(settings::Visitor& v);
  // KEY=VALUE override ("fit_radius_m", ...), not validated (call validate()); throws
  // InputError("<cli>", "traversability.KEY", rule) for an unknown key or a bad value.
  void set(const std::string& key, const std::string& value);
  // Throws InputError("<config>", prefix + "." + field, rule) for a bad value.
  void validate(const std::string& prefix = "traversability") const;
};

struct Traversability {
  double slope_deg = 0.0;
  double flatness = 0.0;  // [m^4]
  double sparsity = 0.0;  // [0, 1]
  double tau = 1.0;       // [0, 1], cost: 0 flat, 1 untraversable
  std::size_t points = 0;
  std::size_t columns = 0;        // window columns
  std::size_t empty_columns = 0;
  double spread = 0.0;            // [cells^4] S of the spread test (0 without empty columns)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // of the fitted plane, n_z >= 0 (+z without a fit)
  bool fitted = false;            // false: off the map or fewer than 3 points (tau 1)
};

// tau at (x, y); 1 (untraversable) off the map or where fewer than 3 points remain.
Traversability putn_traversability(const TerrainMap& map, double x, double y, const TraversabilityConfig& cfg);

// The window's half-width in cells for `cfg` on a grid of `resolution_m`.
int traversability_window_cells(const TraversabilityConfig& cfg, double resolution_m);

// PUTN's edge cost between two nodes of traversability tau1, tau2 joined by a
// segment of `length_m`: length * (1 + 0.1 * (1/(1.0001 - tau1) + 1/(1.0001 - tau2))).
inline double putn_edge_cost(double length_m, double tau1, double tau2) {
  return length_m * (1.0 + 0.1 * (1.0 / (1.0001 - tau1) + 1.0 / (1.0001 - tau2)));
}

}  // namespace capbench
