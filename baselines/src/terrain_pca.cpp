#include "capbench/baselines/terrain_pca.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "capbench/worlds/error.hpp"

namespace capbench {

const std::vector<std::pair<SigmaForm, std::string>>& sigma_form_names() {
  static const std::vector<std::pair<SigmaForm, std::string>> names = {{SigmaForm::kRatio, "ratio"},
                                                                        {SigmaForm::kRms, "rms"}};
  return names;
}

void TerrainPcaConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.number("pca_length_m", length_m, above("m", 0, inf, "PCA footprint along the heading"));
  v.number("pca_width_m", width_m, above("m", 0, inf, "PCA footprint across the heading"));
  v.integer("pca_samples_long", samples_long, closed("", 2, inf, "PCA grid points along the heading"));
  v.integer("pca_samples_lat", samples_lat, closed("", 2, inf, "PCA grid points across the heading"));
  settings::enumeration(v, "sigma_form", sigma_form, sigma_form_names(),
                        settings::described("PCA roughness: ratio 3 lambda_min / sum(lambda), no unit (the "
                                            "original's), or rms sqrt(lambda_min) [m]"));
}

void TerrainPcaConfig::validate(const std::string& prefix) const {
  settings::validate(settings::of(*this), "<config>", prefix + ".");
}

double TerrainSe3::pitch(double yaw) const {
  // The heading's slope on the plane: the plane's height change along (cos, sin).
  const double gx = -normal.x() / normal.z(), gy = -normal.y() / normal.z();
  return std::atan(gx * std::cos(yaw) + gy * std::sin(yaw));
}

double TerrainSe3::roll(double yaw) const {
  // Left side up: the plane rises towards the body's +y = (-sin, cos).
  const double gx = -normal.x() / normal.z(), gy = -normal.y() / normal.z();
  return std::atan(-gx * std::sin(yaw) + gy * std::cos(yaw));
}

TerrainAttitude TerrainSe3::attitude(double yaw) const {
  const double c = normal.z(), cy = std::cos(yaw), sy = std::sin(yaw);
  // t: the normal's component along the heading h; s: the z component of n x h.
  const double t = normal.x() * cy + normal.y() * sy;
  const double s = normal.x() * sy - normal.y() * cy;
  const double r = std::sqrt(std::max(1e-12, 1.0 - t * t));  // |n x h|
  TerrainAttitude a;
  a.inv_cos_varphi_x = 1.0 / r;  // x_b . h = r
  a.sin_phi_x = -c * t / r;      // x_b = (h - t n) / r
  a.inv_cos_varphi_y = r / c;    // y_b . (-sin, cos, 0) = c / r
  a.sin_phi_y = s / r;
  a.inv_cos_xi = 1.0 / c;
  return a;
}

TerrainSe3 terrain_pca(const TerrainMap& map, const Pose2& pose, const TerrainPcaConfig& cfg) {
  TerrainSe3 out;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const int nl = cfg.samples_long, nw = cfg.samples_lat;
  Eigen::Matrix<double, 3, Eigen::Dynamic> pts(3, nl * nw);
  int k = 0;
  for (int a = 0; a < nl; ++a) {
    const double u = (static_cast<double>(a) / (nl - 1) - 0.5) * cfg.length_m;
    for (int b = 0; b < nw; ++b) {
      const double w = (static_cast<double>(b) / (nw - 1) - 0.5) * cfg.width_m;
      const double x = pose.x + c * u - s * w, y = pose.y + s * u + c * w;
      if (!map.contains(x, y)) return out;
      pts.col(k++) = Eigen::Vector3d(x, y, map.height(x, y));
    }
  }
  const Eigen::Vector3d mean = pts.rowwise().mean();
  const Eigen::Matrix3Xd d = pts.colwise() - mean;
  const Eigen::Matrix3d cov = d * d.transpose() / static_cast<double>(k);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);  // eigenvalues ascending
  if (n.z() < 0.0) n = -n;
  if (!(n.z() > 1e-9)) return out;  // a vertical "plane": no height at the pose
  out.normal = n.normalized();
  const double lmin = std::max(0.0, es.eigenvalues()(0));
  if (cfg.sigma_form == SigmaForm::kRms) {
    out.sigma = std::sqrt(lmin);
  } else {
    // The trace is the points' total spread: positive for a footprint of positive size.
    const double sum = es.eigenvalues().sum();
    out.sigma = sum > 0.0 ? 3.0 * lmin / sum : 0.0;
  }
  // Plane through the mean: n . (p - mean) = 0, solved for z at (x, y).
  out.z = mean.z() - (out.normal.x() * (pose.x - mean.x()) + out.normal.y() * (pose.y - mean.y())) / out.normal.z();
  out.ok = true;
  return out;
}

}  // namespace capbench
