#pragma once
// Uneven-Planner's map from SE(2) to the terrain under the robot (Xu et al., "An
// Efficient Trajectory Planner for Car-like Robots on Uneven Terrain", IROS 2023):
// for a planar pose (x, y, yaw), the ground points under the footprint are fitted with
// a plane by PCA; the plane gives the height z at the pose, the unit normal n (so the
// tilt xi with cos(xi) = n_z), and the roughness sigma.
//
// The ground points are taken at FIXED points of the body frame (a grid over the
// footprint rectangle) with bilinear heights, not at the map samples that happen to
// fall inside the rotated rectangle: so (z, sigma, n) vary continuously with the pose
// and a Levenberg-Marquardt back end can differentiate them numerically. On a plane
// the bilinear heights are exact, so sigma is 0 and n the exact normal.
//
// sigma, with lambda_1 <= lambda_2 <= lambda_3 the eigenvalues of the points'
// covariance, is either
//   ratio: 3 lambda_1 / (lambda_1 + lambda_2 + lambda_3), no unit, in [0, 1]: the
//          original's (uneven_map.cpp, UnevenMap::filter). It is relative to the
//          footprint's own spread, so the same bound means less unevenness on a
//          smaller footprint;
//   rms:   sqrt(lambda_1) [m], the RMS distance of the points from the fitted plane
//          (capbench's earlier form), so a bound reads as "that much RMS unevenness".
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "capbench/worlds/pose.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/terrain_map.hpp"

namespace capbench {

enum class SigmaForm { kRatio, kRms };
const std::vector<std::pair<SigmaForm, std::string>>& sigma_form_names();  // "ratio", "rms"

// The ground the plane is fitted to:
//   kScout:     the length_m x width_m rectangle centred on the pose (samples_long x
//               samples_lat grid points), capbench's;
//   kEllipsoid: the original's (uneven_map.cpp, UnevenMap::constructMap): an ellipse of
//               semi-axes ellipsoid_x_m (along the heading) and ellipsoid_y_m, centred
//               ellipsoid_offset_m ahead of the pose along the body's x axis, lying in
//               the plane of the previous fit and refitted `iterations` times (the first
//               fit on level ground). Its points are the grid points (samples_long x
//               samples_lat over the ellipse's bounding box) inside the ellipse, taken
//               at the map's height under them: fixed in the body frame, so the result
//               stays continuous in the pose. The original instead takes the cloud
//               points inside a 3D ellipsoid (semi-axis z 0.1 m), which drops points
//               more than that off the plane; here none is dropped.
enum class PcaFootprint { kScout, kEllipsoid };
const std::vector<std::pair<PcaFootprint, std::string>>& pca_footprint_names();  // "scout", "ellipsoid"

struct TerrainPcaConfig {
  double length_m = 0.93;  // footprint along the heading [m] (the Scout's body)
  double width_m = 0.70;   // footprint across [m]
  int samples_long = 7;    // grid points along the heading (>= 2)
  int samples_lat = 5;     // grid points across (>= 2)
  SigmaForm sigma_form = SigmaForm::kRatio;  // the original's
  PcaFootprint footprint = PcaFootprint::kScout;
  double ellipsoid_x_m = 0.2;       // [m] kEllipsoid: semi-axis along the heading (ellipsoid_x)
  double ellipsoid_y_m = 0.1;       // [m] kEllipsoid: semi-axis across (ellipsoid_y)
  double ellipsoid_offset_m = 0.12; // [m] kEllipsoid: centre ahead of the pose along the body's x
  int iterations = 2;               // kEllipsoid: fits, each in the plane of the last (iter_num)

  // Every field above, once (settings.hpp), under the flat keys pca_length_m,
  // pca_width_m, pca_samples_long, pca_samples_lat, sigma_form, pca_footprint,
  // pca_ellipsoid_x_m, pca_ellipsoid_y_m, pca_ellipsoid_offset_m and pca_iterations.
  void fields(settings::Visitor& v);
  // Throws InputError("<config>", prefix + "." + field, rule).
  void validate(const std::string& prefix = "uneven") const;
};

// The original's attitude quantities of a body lying on the plane with heading yaw
// (uneven_map.h, UnevenMap::getTerrainVariables): body axes z_b = n,
// y_b = n x h / |n x h| with h = (cos yaw, sin yaw, 0) the planar heading, x_b = y_b x n.
// phi_x and phi_y are the elevations of x_b and y_b (sin = their z components: x_b up
// is nose up, y_b up is left side up); varphi_x and varphi_y are the angles of x_b and
// y_b to the planar heading h and to its left normal (-sin yaw, cos yaw, 0), so a
// planar speed v is v / cos(varphi_x) along x_b. On the fall line phi_x is the slope
// and phi_y zero; along a contour phi_y is the slope and phi_x zero.
struct TerrainAttitude {
  double inv_cos_varphi_x = 1.0;
  double sin_phi_x = 0.0;
  double inv_cos_varphi_y = 1.0;
  double sin_phi_y = 0.0;
  double inv_cos_xi = 1.0;  // 1 / n_z: a planar yaw rate omega is omega / cos(xi) about n
};

struct TerrainSe3 {
  bool ok = false;  // false when a footprint point lies off the map
  double z = 0.0;   // [m] plane height at the pose's (x, y)
  double sigma = 0.0;  // roughness in the config's sigma_form (ratio: no unit; rms: m)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, n_z > 0
  double cos_xi() const { return normal.z(); }
  // Pitch (nose up positive) and roll (left side up positive) of a body lying on the
  // plane with heading yaw [rad], the body's x axis projecting onto the heading.
  double pitch(double yaw) const;
  double roll(double yaw) const;
  TerrainAttitude attitude(double yaw) const;
};

TerrainSe3 terrain_pca(const TerrainMap& map, const Pose2& pose, const TerrainPcaConfig& cfg);

}  // namespace capbench
