#include "capbench/baselines/global_sources.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "capbench/baselines/hybrid_astar.hpp"
#include "capbench/baselines/pf_rrt.hpp"
#include "capbench/baselines/plane_fit.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

std::vector<std::string> global_source_names() { return {"hybrid_astar", "pf_rrt", "none"}; }

namespace {

// The config of a known source with `overrides` set and validated; throws as
// make_global_path_source. A "preset" replaces the whole config, so it goes first.
template <class Config>
Config resolved(const ParamOverrides& overrides) {
  Config cfg;
  for (const auto& [k, v] : overrides)
    if (k == "preset") cfg.set(k, v);
  for (const auto& [k, v] : overrides)
    if (k != "preset") cfg.set(k, v);
  cfg.validate();
  return cfg;
}

void check_name(const std::string& name, const ParamOverrides& overrides) {
  if (name == "hybrid_astar" || name == "pf_rrt") return;
  if (name == "none") {
    if (!overrides.empty()) throw InputError("<cli>", "--param", "the target-only source 'none' takes no parameters");
    return;
  }
  throw InputError("<cli>", "--global", "unknown global path source '" + name + "' (known: hybrid_astar, pf_rrt, none)");
}

}  // namespace

std::unique_ptr<GlobalPathSource> make_global_path_source(const std::string& name, const RobotSpec& robot,
                                                          std::uint64_t seed, const ParamOverrides& overrides) {
  check_name(name, overrides);
  if (name == "hybrid_astar") return std::make_unique<HybridAStar>(robot, resolved<HybridAStarConfig>(overrides));
  if (name == "pf_rrt") return std::make_unique<PfRrtStar>(robot, resolved<PfRrtConfig>(overrides), seed);
  return nullptr;  // none
}

nlohmann::ordered_json global_source_config(const std::string& name, const RobotSpec&,
                                            const ParamOverrides& overrides) {
  check_name(name, overrides);
  if (name == "hybrid_astar") {
    const auto cfg = resolved<HybridAStarConfig>(overrides);
    return settings::to_json(settings::of(cfg));
  }
  if (name == "pf_rrt") {
    const auto cfg = resolved<PfRrtConfig>(overrides);
    return settings::to_json(settings::of(cfg));
  }
  return nlohmann::ordered_json::object();  // none
}

GlobalPath resample_path(const std::vector<Pose2>& points, double spacing) {
  GlobalPath out;
  out.spacing = spacing;
  if (points.empty()) return out;
  // Drop repeated positions (turns on the spot): a global path is a route in the plane.
  std::vector<Pose2> p;
  p.reserve(points.size());
  for (const auto& q : points)
    if (p.empty() || std::hypot(q.x - p.back().x, q.y - p.back().y) > 1e-9) p.push_back(q);
  if (p.size() == 1) {
    out.poses = p;
    return out;
  }
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + std::hypot(p[k].x - p[k - 1].x, p[k].y - p[k - 1].y);
  const double total = s.back();
  const int n = std::max(1, static_cast<int>(std::ceil(total / spacing - 1e-9)));
  std::size_t seg = 0;
  for (int k = 0; k <= n; ++k) {
    const double sk = std::min(total, total * k / n);
    while (seg + 2 < p.size() && s[seg + 1] < sk) ++seg;
    const double len = s[seg + 1] - s[seg];
    const double f = len > 0 ? std::clamp((sk - s[seg]) / len, 0.0, 1.0) : 0.0;
    const double dx = p[seg + 1].x - p[seg].x, dy = p[seg + 1].y - p[seg].y;
    out.poses.push_back({p[seg].x + f * dx, p[seg].y + f * dy, std::atan2(dy, dx)});
  }
  return out;
}

bool footprint_hits_obstacle(const TerrainMap& map, const Pose2& pose, double length, double width) {
  const auto& g = map.geometry();
  const double r = 0.5 * std::hypot(length, width);
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const int i0 = std::max(0, g.nearest_i(pose.x - r) - 1), i1 = std::min(g.nx - 1, g.nearest_i(pose.x + r) + 1);
  const int j0 = std::max(0, g.nearest_j(pose.y - r) - 1), j1 = std::min(g.ny - 1, g.nearest_j(pose.y + r) + 1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      if (!map.obstacle_cell(i, j)) continue;
      const double dx = g.x_of(i) - pose.x, dy = g.y_of(j) - pose.y;
      const double u = c * dx + s * dy, v = -s * dx + c * dy;
      if (std::abs(u) <= 0.5 * length && std::abs(v) <= 0.5 * width) return true;
    }
  return false;
}

GlobalPathStats measure_path(const TerrainMap& map, const GlobalPath& path, const RobotSpec& robot) {
  GlobalPathStats st;
  st.length_m = path.length();
  st.min_clearance_m = std::numeric_limits<double>::infinity();
  const auto& p = path.poses;
  for (std::size_t k = 0; k < p.size(); ++k) {
    st.min_clearance_m = std::min(st.min_clearance_m, map.clearance(p[k].x, p[k].y));
    if (footprint_hits_obstacle(map, p[k], robot.body_length, robot.body_width)) ++st.footprint_collisions;
    st.max_slope_deg = std::max(st.max_slope_deg, map.slope_rad(p[k].x, p[k].y) * 180.0 / M_PI);
    if (k + 1 == p.size()) break;
    const double d = std::hypot(p[k + 1].x - p[k].x, p[k + 1].y - p[k].y);
    const int m = static_cast<int>(std::ceil(d / 0.05));
    for (int q = 1; q < m; ++q) {
      const double f = static_cast<double>(q) / m;
      const double x = p[k].x + f * (p[k + 1].x - p[k].x), y = p[k].y + f * (p[k + 1].y - p[k].y);
      st.max_slope_deg = std::max(st.max_slope_deg, map.slope_rad(x, y) * 180.0 / M_PI);
      st.min_clearance_m = std::min(st.min_clearance_m, map.clearance(x, y));
    }
  }
  return st;
}

PathAttitude path_attitude(const TerrainMap& map, const GlobalPath& path, const RobotSpec& robot) {
  PathAttitude a;
  const auto& g = map.geometry();
  // A lattice over the contact rectangle no coarser than the map, its corners the four
  // wheel contacts.
  const int nl = std::max(2, static_cast<int>(std::ceil(robot.wheelbase / g.resolution - 1e-9)) + 1);
  const int nw = std::max(2, static_cast<int>(std::ceil(robot.track / g.resolution - 1e-9)) + 1);
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(static_cast<std::size_t>(nl * nw));
  for (std::size_t k = 0; k < path.poses.size(); ++k) {
    const Pose2& p = path.poses[k];
    const Eigen::Vector2d f(std::cos(p.yaw), std::sin(p.yaw)), l(-std::sin(p.yaw), std::cos(p.yaw));
    pts.clear();
    for (int a_i = 0; a_i < nl; ++a_i)
      for (int b_i = 0; b_i < nw; ++b_i) {
        const double u = robot.wheelbase * (static_cast<double>(a_i) / (nl - 1) - 0.5);
        const double v = robot.track * (static_cast<double>(b_i) / (nw - 1) - 0.5);
        const Eigen::Vector2d q = Eigen::Vector2d(p.x, p.y) + u * f + v * l;
        // Trees are burnt into the mapped heights; they are not ground to stand on.
        if (!map.contains(q.x(), q.y()) || map.is_obstacle(q.x(), q.y())) continue;
        pts.emplace_back(q.x(), q.y(), map.height(q.x(), q.y()));
      }
    const PlaneFit fit = fit_plane_svd(pts);
    if (!fit.ok) continue;
    ++a.fitted_poses;
    // A rigid body on the plane with heading yaw: tan(pitch) = -(n . f) / n_z,
    // sin(roll) = -(n . l), magnitudes only (nose-up and nose-down count alike).
    const Eigen::Vector3d& n = fit.normal;
    const double nf = n.x() * f.x() + n.y() * f.y(), nl_ = n.x() * l.x() + n.y() * l.y();
    const double pitch = std::atan2(std::abs(nf), n.z());
    const double roll = std::asin(std::min(1.0, std::abs(nl_)));
    if (pitch > a.max_pitch_rad) a.max_pitch_rad = pitch, a.max_pitch_pose = k;
    if (roll > a.max_roll_rad) a.max_roll_rad = roll, a.max_roll_pose = k;
  }
  return a;
}

}  // namespace capbench
