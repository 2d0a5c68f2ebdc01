#pragma once
// Ground normal field F_GN (Eq. 10-16 of the paper): a continuous (z, normal) anywhere
// in the local map.
//
// Per cell (grid sample) a height and a unit normal come from an SVD plane fit of the
// 3x3 samples around it (clamped at the map border). Between cells, every channel
// (z, nx, ny, nz) is predicted by textbook ordinary Kriging over the 3x3 cells around
// the cell containing the query, with the variogram below; the normal is then
// renormalised. Heights are Kriged as residuals to the centre cell's fitted plane, so
// that planes come out exact in z as well as in the normal. The 9 offsets are the same
// for every cell, so the Kriging matrix and its inverse depend only on the grid
// geometry and are computed once; a query solves only the right-hand side (which
// depends only on the position within the cell, and with the Gaussian variogram
// separates into 3 + 3 exponentials). Each cell's plane fit is made when a query first
// needs it: a plan touches a few hundred of a local map's thousands of cells.
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

struct GroundNormalFieldConfig {
  // Gaussian variogram gamma(d) = sill * (1 - exp(-(d/range)^2)), nugget 0, so the
  // predictor interpolates the cell values exactly (to ~1e-10 relative: a long range
  // costs conditioning). The sill does not change the weights. `range` in cell sizes
  // [-]: a long range makes ordinary Kriging on the 3x3 support nearly reproduce linear
  // and quadratic trends; measured at a cell border, a linear trend comes out 0.4 % of
  // a cell step off at 10 cells but 14 % off at 1.5 cells, which showed as 2 cm height
  // jumps across cell borders on a Gaussian hill.
  double variogram_range_cells = 10.0;
  // Radius of the per-cell plane fit in samples: 1 = the 3x3 samples.
  int fit_radius = 1;
  void fields(settings::Visitor& v);
  void validate() const;  // InputError("<config>", "cap.<field>", rule)
};

class GroundNormalField {
 public:
  // Throws InputError("<map>", "heights", ...) when the map has fewer than 3x3 samples.
  explicit GroundNormalField(const TerrainMap& local_map, const GroundNormalFieldConfig& config = {});

  struct Sample {
    double z = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, z > 0
  };
  // Queries clamp (x, y) into the map.
  Sample at(double x, double y) const;
  // at(x, y).normal alone (the same value, without the height): the solver's hot path.
  Eigen::Vector3d normal_at(double x, double y) const;

  // A query's factors along one axis: the centre sample (clamped one sample inside the
  // map), the offset from it in cell units, and the Gaussian variogram's three
  // exponentials. They depend on that coordinate alone, so queries that share an x (or
  // a y), as a finite-difference stencil's do, can share them: normal_at(axis_x(x),
  // axis_y(y)) is normal_at(x, y) to the bit.
  struct Axis {
    int c = 0;
    double q = 0.0;
    double dq = 0.0;  // d q / d coordinate [1/m]: 1 / resolution, 0 where the coordinate was clamped
    double e[3] = {0.0, 0.0, 0.0};
  };
  Axis axis_x(double x) const;
  Axis axis_y(double y) const;
  Eigen::Vector3d normal_at(const Axis& ax, const Axis& ay) const;

  // The normal and its exact derivatives in x and y [1/m], from the Kriging weights'
  // derivatives (the exponentials' own: d e / d q = -2 u e / range^2) within the query's
  // 3x3 support. `n` is normal_at(x, y) to the bit. The derivatives are those of the
  // unit vector; they are 0 along a clamped coordinate and where the normal was
  // clamped below 90 deg (upward()'s wall case). The support moves at cell borders, so
  // the normal is continuous there only to within the Kriging's reproduction of the
  // cells (the test GroundNormalField.GaussianHill bounds the jump) and its derivative
  // jumps: a stencil half a cell wide (TiltExcessCost's central differences) averages
  // over that, this does not.
  struct NormalGradient {
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ(), dx = Eigen::Vector3d::Zero(), dy = Eigen::Vector3d::Zero();
  };
  NormalGradient normal_gradient(double x, double y) const;

  // Per-cell values (the SVD fit) at sample (i, j).
  double cell_z(int i, int j) const { return cz_[idx(i, j)]; }
  Eigen::Vector3d cell_normal(int i, int j) const { return normal_of(i, j); }
  const GridGeometry& geometry() const { return g_; }

 private:
  std::size_t idx(int i, int j) const { return static_cast<std::size_t>(j) * g_.nx + i; }
  double gamma(double d) const;
  // The axis of coordinate v on a grid axis starting at `origin` with n samples.
  Axis axis(double v, double origin, int n) const;
  // The Kriging weights of the 9 cells around (ax.c, ay.c).
  void weights(const Axis& ax, const Axis& ay, double lambda[9]) const;
  // Their derivatives along x (ax.dq) and y (ay.dq).
  void weight_gradients(const Axis& ax, const Axis& ay, double lx[9], double ly[9]) const;
  GridGeometry g_;
  GroundNormalFieldConfig cfg_;
  std::vector<double> cz_;
  // The per-cell fits are made on first use (normal_of), so a query is const but not
  // thread-safe: one field per planner, queried from one thread (as CAP does).
  const Eigen::Vector3d& normal_of(int i, int j) const;
  mutable std::vector<Eigen::Vector3d> cn_;
  mutable std::vector<unsigned char> fitted_;
  Eigen::Matrix<double, 10, 10> kinv_;  // inverse of the ordinary-Kriging matrix (9 + Lagrange)
  double inv_range2_ = 0.0;              // 1 / variogram_range_cells^2
};

}  // namespace capbench
