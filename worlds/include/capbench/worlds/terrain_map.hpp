#pragma once
// The one terrain query every planner and the simulator share: a heightfield plus
// layers derived from it once at construction (obstacle cells, distance to the
// nearest obstacle). Immutable after construction, so every query is const and
// safe to call from any number of threads.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "capbench/worlds/heightfield.hpp"

namespace capbench {

struct TerrainMapOptions {
  // A sample is an obstacle (a tree, a wall) when it rises above a sample within
  // `obstacle_radius_m` by more than `obstacle_step_m` and more steeply than
  // `obstacle_slope_deg`. Natural ground in the built-in worlds stays below 65 deg.
  double obstacle_slope_deg = 70.0;
  double obstacle_step_m = 0.15;
  double obstacle_radius_m = 0.45;
};

class TerrainMap {
 public:
  explicit TerrainMap(Heightfield hf, TerrainMapOptions options = {});

  const Heightfield& heightfield() const { return hf_; }
  const GridGeometry& geometry() const { return hf_.geometry(); }
  const TerrainMapOptions& options() const { return opt_; }
  bool contains(double x, double y) const { return hf_.contains(x, y); }

  double height(double x, double y) const { return hf_.height(x, y); }
  Eigen::Vector2d gradient(double x, double y) const { return hf_.gradient(x, y); }
  Eigen::Vector3d normal(double x, double y) const { return hf_.normal(x, y); }
  double slope_rad(double x, double y) const { return hf_.slope_rad(x, y); }

  bool obstacle_cell(int i, int j) const { return obstacle_[idx(i, j)] != 0; }
  bool is_obstacle(double x, double y) const;  // nearest sample; false outside the map
  std::size_t obstacle_count() const { return n_obstacles_; }
  // Centre of the obstacle sample nearest to (x, y) (by the precomputed distance
  // transform of the nearest grid sample); false when the map has no obstacle.
  bool nearest_obstacle(double x, double y, Eigen::Vector2d* centre) const;
  // Euclidean distance [m] from (x, y) to the nearest obstacle sample centre;
  // +infinity when there is none.
  double clearance(double x, double y) const;

 private:
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * hf_.nx() + i; }
  Heightfield hf_;
  TerrainMapOptions opt_;
  std::vector<std::uint8_t> obstacle_;
  std::vector<std::int32_t> nearest_;  // index of the nearest obstacle sample, -1 if none
  std::size_t n_obstacles_ = 0;
};

}  // namespace capbench
