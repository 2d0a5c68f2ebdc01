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

const std::vector<std::pair<PcaFootprint, std::string>>& pca_footprint_names() {
  static const std::vector<std::pair<PcaFootprint, std::string>> names = {{PcaFootprint::kScout, "scout"},
                                                                          {PcaFootprint::kEllipsoid, "ellipsoid"}};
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
  settings::enumeration(v, "pca_footprint", footprint, pca_footprint_names(),
                        settings::described("PCA ground: scout (pca_length_m x pca_width_m rectangle centred on the "
                                            "pose) or ellipsoid (the original's ellipse ahead of the pose, refitted)"));
  v.number("pca_ellipsoid_x_m", ellipsoid_x_m, above("m", 0, inf, "pca_footprint ellipsoid: semi-axis along the heading"));
  v.number("pca_ellipsoid_y_m", ellipsoid_y_m, above("m", 0, inf, "pca_footprint ellipsoid: semi-axis across"));
  v.number("pca_ellipsoid_offset_m", ellipsoid_offset_m,
           closed("m", -inf, inf, "pca_footprint ellipsoid: centre ahead of the pose along the body's x axis"));
  v.integer("pca_iterations", iterations,
            closed("", 1, 10, "pca_footprint ellipsoid: fits, each in the plane of the previous one"));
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

namespace {

// The plane fit of the points' columns into `out` (normal, sigma, z at the pose);
// false for a vertical "plane".
bool fit_plane(const Eigen::Matrix3Xd& pts, const Pose2& pose, const TerrainPcaConfig& cfg, TerrainSe3& out) {
  const Eigen::Index k = pts.cols();
  const Eigen::Vector3d mean = pts.rowwise().mean();
  const Eigen::Matrix3Xd d = pts.colwise() - mean;
  const Eigen::Matrix3d cov = d * d.transpose() / static_cast<double>(k);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);  // eigenvalues ascending
  if (n.z() < 0.0) n = -n;
  if (!(n.z() > 1e-9)) return false;  // a vertical "plane": no height at the pose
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
  return true;
}

TerrainSe3 scout_rectangle(const TerrainMap& map, const Pose2& pose, const TerrainPcaConfig& cfg) {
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
  out.ok = fit_plane(pts, pose, cfg, out);
  return out;
}

TerrainSe3 ellipse_ahead(const TerrainMap& map, const Pose2& pose, const TerrainPcaConfig& cfg) {
  TerrainSe3 out;
  // The grid points of the ellipse's bounding box that lie inside it (body frame).
  const int nl = cfg.samples_long, nw = cfg.samples_lat;
  std::vector<std::pair<double, double>> uv;
  for (int a = 0; a < nl; ++a) {
    const double u = (2.0 * a / (nl - 1) - 1.0) * cfg.ellipsoid_x_m;
    for (int b = 0; b < nw; ++b) {
      const double w = (2.0 * b / (nw - 1) - 1.0) * cfg.ellipsoid_y_m;
      const double r = u * u / (cfg.ellipsoid_x_m * cfg.ellipsoid_x_m) + w * w / (cfg.ellipsoid_y_m * cfg.ellipsoid_y_m);
      if (r <= 1.0 + 1e-12) uv.emplace_back(u, w);
    }
  }
  const Eigen::Vector3d h(std::cos(pose.yaw), std::sin(pose.yaw), 0.0);
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // the first fit on level ground
  Eigen::Matrix3Xd pts(3, static_cast<Eigen::Index>(uv.size()));
  for (int it = 0; it < cfg.iterations; ++it) {
    // Body axes on the current plane (uneven_map.cpp): y_b = n x h / |n x h|, x_b = y_b x n.
    const Eigen::Vector3d yb = n.cross(h).normalized(), xb = yb.cross(n);
    const double cx = pose.x + cfg.ellipsoid_offset_m * xb.x(), cy = pose.y + cfg.ellipsoid_offset_m * xb.y();
    for (std::size_t q = 0; q < uv.size(); ++q) {
      const double x = cx + uv[q].first * xb.x() + uv[q].second * yb.x();
      const double y = cy + uv[q].first * xb.y() + uv[q].second * yb.y();
      if (!map.contains(x, y)) return TerrainSe3{};
      pts.col(static_cast<Eigen::Index>(q)) = Eigen::Vector3d(x, y, map.height(x, y));
    }
    if (!fit_plane(pts, pose, cfg, out)) return TerrainSe3{};
    n = out.normal;
  }
  out.ok = true;
  return out;
}

}  // namespace

TerrainSe3 terrain_pca(const TerrainMap& map, const Pose2& pose, const TerrainPcaConfig& cfg) {
  return cfg.footprint == PcaFootprint::kEllipsoid ? ellipse_ahead(map, pose, cfg) : scout_rectangle(map, pose, cfg);
}

}  // namespace capbench
