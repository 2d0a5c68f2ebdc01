#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "capbench/render/scene.hpp"

namespace capbench::render {

namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }
}  // namespace

Eigen::Matrix4d Camera::view() const {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  // Looking along `up`: any side vector will do, keep the image upright along +y.
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitY());
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.block<1, 3>(0, 0) = s.transpose();
  v.block<1, 3>(1, 0) = u.transpose();
  v.block<1, 3>(2, 0) = -f.transpose();
  v(0, 3) = -s.dot(eye);
  v(1, 3) = -u.dot(eye);
  v(2, 3) = f.dot(eye);
  return v;
}

Eigen::Matrix4d Camera::projection(double aspect) const {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  const double n = near_m, f = far_m;
  if (orthographic) {
    const double t = 0.5 * ortho_height, r = t * aspect;
    p(0, 0) = 1.0 / r;
    p(1, 1) = 1.0 / t;
    p(2, 2) = -2.0 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1.0;
  } else {
    const double t = 1.0 / std::tan(0.5 * rad(fov_y_deg));
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2.0 * f * n / (f - n);
    p(3, 2) = -1.0;
  }
  return p;
}

std::optional<Camera::Projected> Camera::project(const Eigen::Vector3d& p, int width, int height) const {
  const Eigen::Vector4d clip = projection(static_cast<double>(width) / height) * view() * p.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  if ((ndc.array().abs() > 1.0).any()) return std::nullopt;
  return Projected{0.5 * (ndc.x() + 1.0) * width, 0.5 * (1.0 - ndc.y()) * height, 0.5 * (ndc.z() + 1.0)};
}

Camera chase_camera(const Eigen::Vector3d& position, double yaw, double distance, double height) {
  Camera c;
  const Eigen::Vector3d f(std::cos(yaw), std::sin(yaw), 0.0);
  c.eye = position - distance * f + Eigen::Vector3d(0, 0, height);
  c.target = position + 0.4 * distance * f;
  c.fov_y_deg = 50.0;
  c.near_m = 0.1;
  c.far_m = 300.0;
  return c;
}

Camera top_camera(const GridGeometry& grid, double z_min, double z_max, double aspect) {
  Camera c;
  const Eigen::Vector3d centre(grid.origin_x + 0.5 * grid.size_x(), grid.origin_y + 0.5 * grid.size_y(),
                               0.5 * (z_min + z_max));
  c.orthographic = true;
  c.ortho_height = 1.04 * std::max(grid.size_y(), grid.size_x() / aspect);
  c.eye = Eigen::Vector3d(centre.x(), centre.y(), z_max + 10.0);
  c.target = centre;
  c.up = Eigen::Vector3d::UnitY();
  c.near_m = 1.0;
  c.far_m = (z_max - z_min) + 30.0;
  return c;
}

Camera orbit_camera(const Eigen::Vector3d& centre, double radius, double azimuth_deg, double elevation_deg,
                    double fov_y_deg) {
  Camera c;
  const double az = rad(azimuth_deg), el = rad(elevation_deg);
  const double d = radius / std::tan(0.5 * rad(fov_y_deg));
  c.eye = centre + d * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  c.target = centre;
  c.fov_y_deg = fov_y_deg;
  c.near_m = std::max(0.1, 0.02 * d);
  c.far_m = 4.0 * d + 4.0 * radius;
  return c;
}

}  // namespace capbench::render
