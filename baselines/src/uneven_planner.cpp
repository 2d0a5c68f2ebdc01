#include "capbench/baselines/uneven_planner.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "capbench/baselines/global_sources.hpp"
#include "capbench/baselines/teb_planner.hpp"
#include "capbench/planners/last_evaluation.hpp"
#include "capbench/planners/teb_terms.hpp"
#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

// The two terrain hinges of one pose on the continuous PCA map; with `alm`, the
// augmented-Lagrangian residuals of cos_min + margin - cos(xi) <= 0 and
// sigma - (sigma_max - margin) <= 0 instead (the hinges' margins, so that a solution
// at its bound lies inside the original's).
struct TerrainHinge {
  const TerrainMap* map;
  TerrainPcaConfig pca;
  double sw, cos_min, cos_margin, sigma_max, sigma_margin;
  bool alm = false;
  double rho = 1.0, mu_cos = 0.0, mu_sigma = 0.0;
  bool operator()(const double* p, double* r) const {
    const TerrainSe3 t = terrain_pca(*map, {p[0], p[1], p[2]}, pca);
    if (!t.ok) {
      r[0] = r[1] = 0.0;  // off the local map: nothing known there
      return true;
    }
    if (alm) {
      r[0] = std::sqrt(rho) * std::max(0.0, cos_min + cos_margin - t.cos_xi() + mu_cos / rho);
      r[1] = std::sqrt(rho) * std::max(0.0, t.sigma - (sigma_max - sigma_margin) + mu_sigma / rho);
      return true;
    }
    r[0] = sw * std::max(0.0, cos_min + cos_margin - t.cos_xi());
    r[1] = sw * std::max(0.0, t.sigma - (sigma_max - sigma_margin));
    return true;
  }
};

// The original's roughness cost rho_ter * integral of sigma^2 dt (alm_traj_opt), per
// band segment: residual sqrt(w dt) sigma at the segment's midpoint pose, so that the
// squared sum is w sum(sigma^2 dt) (the band's 1/2 cost convention, as every term).
struct RoughnessCostTerm {
  const TerrainMap* map;
  TerrainPcaConfig pca;
  double w;
  bool operator()(const double* pa, const double* pb, const double* dt, double* r) const {
    const double yaw = pa[2] + 0.5 * wrap_angle(pb[2] - pa[2]);
    const TerrainSe3 t = terrain_pca(*map, {0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1]), yaw}, pca);
    r[0] = t.ok ? std::sqrt(w * std::max(0.0, dt[0])) * t.sigma : 0.0;
    return true;
  }
};

// Pose (x, y, yaw) -> the original's attitude quantities under its PCA footprint, as
// five numbers for Ceres: inv_cos_varphi_x, sin_phi_x, inv_cos_varphi_y, sin_phi_y,
// inv_cos_xi. Off the map, flat ground (nothing known there).
struct AttitudeFunctor {
  const TerrainMap* map;
  TerrainPcaConfig pca;
  bool operator()(const double* p, double* out) const {
    const TerrainSe3 t = terrain_pca(*map, {p[0], p[1], p[2]}, pca);
    const TerrainAttitude a = t.ok ? t.attitude(p[2]) : TerrainAttitude{};
    out[0] = a.inv_cos_varphi_x;
    out[1] = a.sin_phi_x;
    out[2] = a.inv_cos_varphi_y;
    out[3] = a.sin_phi_y;
    out[4] = a.inv_cos_xi;
    return true;
  }
};

// The PCA is not templated: its derivatives by central differences, wrapped so that
// the kinematic part around it is differentiated automatically.
ceres::CostFunction* attitude_cost(const TerrainMap& map, const TerrainPcaConfig& pca) {
  return new ceres::NumericDiffCostFunction<AttitudeFunctor, ceres::CENTRAL, 5, 3>(new AttitudeFunctor{&map, pca});
}

// The augmented-Lagrangian residual of an inequality g <= 0 with multiplier mu and
// penalty rho: sqrt(rho) max(0, g + mu / rho), whose cost 1/2 r^2 is the PHR term
// rho/2 max(0, g + mu/rho)^2 of alm_traj_opt (up to a constant in the parameters).
template <typename T>
T alm_residual(const T& g, double rho, double mu) {
  const T e = g + T(mu / rho);
  return e > T(0) ? T(std::sqrt(rho)) * e : T(0);
}

// g = |a_lon / cos(varphi_x) + g sin(phi_x)| - (a_lon_max - eps) at b of a -> b -> c,
// with the attitude `att` at b (AttitudeFunctor's five numbers).
template <typename T>
T longitudinal_g(const T* pa, const T* pb, const T* pc, const T* dt1, const T* dt2, const T* att,
                 const uneven_terms::DynamicBounds& b, T* ax_out) {
  namespace tt = teb_terms;
  T v1, w1, v2, w2;
  tt::segment_velocity(pa, pb, dt1, &v1, &w1);
  tt::segment_velocity(pb, pc, dt2, &v2, &w2);
  const T a_lon = T(2) * (v2 - v1) / (dt1[0] + dt2[0]);
  const T ax = a_lon * att[0] + T(b.gravity) * att[1];
  *ax_out = ax;
  return (ax < T(0) ? -ax : ax) - T(b.a_lon_max - b.eps);
}

// The midpoint pose of the segment a -> b.
template <typename T>
void segment_mid(const T* pa, const T* pb, T* mid) {
  mid[0] = T(0.5) * (pa[0] + pb[0]);
  mid[1] = T(0.5) * (pa[1] + pb[1]);
  mid[2] = pa[2] + T(0.5) * teb_terms::wrap(pb[2] - pa[2]);
}

// The lateral acceleration ay and the curvature kappa of segment a -> b with the
// attitude `att` at its midpoint.
template <typename T>
void segment_values(const T* pa, const T* pb, const T* dt, const T* att, const uneven_terms::DynamicBounds& b, T* ay,
                    T* kappa) {
  using std::sqrt;
  T v, w;
  teb_terms::segment_velocity(pa, pb, dt, &v, &w);
  *ay = v * w * att[2] + T(b.gravity) * att[3];
  const T wz = w * att[4], vx = v * att[0];
  *kappa = wz / sqrt(vx * vx + T(b.curvature_delta));
}

// |a_lon / cos(varphi_x) + g sin(phi_x)| <= a_lon_max at the middle pose of a -> b -> c.
struct LongitudinalTerm {
  LongitudinalTerm(const TerrainMap& map, const TerrainPcaConfig& pca, const uneven_terms::DynamicBounds& b)
      : attitude(attitude_cost(map, pca)), bounds(b) {}
  ceres::CostFunctionToFunctor<5, 3> attitude;
  uneven_terms::DynamicBounds bounds;
  template <typename T>
  bool operator()(const T* pa, const T* pb, const T* pc, const T* dt1, const T* dt2, T* r) const {
    T att[5], ax;
    attitude(pb, att);
    const T g = longitudinal_g(pa, pb, pc, dt1, dt2, att, bounds, &ax);
    if (!bounds.gravity_acc) r[0] = T(0);
    else if (bounds.alm) r[0] = alm_residual(g, bounds.rho, bounds.mu_lon);
    else r[0] = T(bounds.sw) * teb_terms::hinge_abs(ax, bounds.a_lon_max, bounds.eps);
    return true;
  }
};

// The lateral bound |v omega / cos(varphi_y) + g sin(phi_y)| <= a_lat_max and the
// curvature bound |omega / cos(xi)| / sqrt((v / cos(varphi_x))^2 + delta) <= kappa_max
// of the segment a -> b, with the terrain at its midpoint pose.
struct SegmentTerm {
  SegmentTerm(const TerrainMap& map, const TerrainPcaConfig& pca, const uneven_terms::DynamicBounds& b)
      : attitude(attitude_cost(map, pca)), bounds(b) {}
  ceres::CostFunctionToFunctor<5, 3> attitude;
  uneven_terms::DynamicBounds bounds;
  template <typename T>
  bool operator()(const T* pa, const T* pb, const T* dt, T* r) const {
    namespace tt = teb_terms;
    T mid[3], att[5], ay, kappa;
    segment_mid(pa, pb, mid);
    attitude(mid, att);
    segment_values(pa, pb, dt, att, bounds, &ay, &kappa);
    const auto absT = [](const T& x) { return x < T(0) ? -x : x; };
    if (!bounds.gravity_acc) r[0] = T(0);
    else if (bounds.alm) r[0] = alm_residual(absT(ay) - T(bounds.a_lat_max - bounds.eps), bounds.rho, bounds.mu_lat);
    else r[0] = T(bounds.sw) * tt::hinge_abs(ay, bounds.a_lat_max, bounds.eps);
    if (!bounds.curvature) r[1] = T(0);
    else if (bounds.alm) r[1] = alm_residual(absT(kappa) - T(bounds.curvature_max - bounds.eps), bounds.rho, bounds.mu_curv);
    else r[1] = T(bounds.sw) * tt::hinge_abs(kappa, bounds.curvature_max, bounds.eps);
    return true;
  }
};

class UnevenHook final : public TebTermHook {
 public:
  UnevenHook(const TerrainMap& map, const UnevenConfig& c) : map_(map), cfg_(c) {}

  void prepare(const Band& band) override {
    if (cfg_.constraint_method == ConstraintMethod::kAlm) update_multipliers(band);
    const std::size_t n = band.size();
    fv_.assign(n, 1.0);
    fw_.assign(n, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& p = band.poses[k];
      const TerrainSe3 t = terrain_pca(map_, {p[0], p[1], p[2]}, cfg_.pca);
      if (!t.ok) continue;
      // Floor at 0.2: beyond 78 deg the hinges above already forbid the pose.
      fv_[k] = std::max(0.2, std::cos(t.pitch(p[2])));
      fw_[k] = std::max(0.2, t.cos_xi());
    }
  }

  void add_terms(TermSink& sink, Band& band, std::size_t first, std::size_t last) override {
    namespace tt = teb_terms;
    const TebConfig& c = cfg_.teb;
    const double eps = c.penalty_epsilon;
    const std::size_t n = band.size();
    const double sw = std::sqrt(cfg_.w_terrain);
    const bool alm = cfg_.constraint_method == ConstraintMethod::kAlm;
    for (std::size_t k = first; k <= last && k < n; ++k) {
      auto* hinge = new TerrainHinge{&map_, cfg_.pca, sw, cfg_.cos_xi_min, cfg_.cos_xi_margin, cfg_.sigma_max,
                                     cfg_.sigma_margin};
      if (alm) {
        hinge->alm = true;
        hinge->rho = rho_terrain_;
        hinge->mu_cos = mu_cos_[k];
        hinge->mu_sigma = mu_sigma_[k];
      }
      sink.add(new LastEvaluation(new ceres::NumericDiffCostFunction<TerrainHinge, ceres::CENTRAL, 2, 3>(hinge)),
               {band.poses[k].data()});
    }
    if (cfg_.w_roughness_cost > 0.0) {
      for (std::size_t k = 0; k + 1 < n; ++k)
        sink.add(new LastEvaluation(new ceres::NumericDiffCostFunction<RoughnessCostTerm, ceres::CENTRAL, 1, 3, 3, 1>(
                     new RoughnessCostTerm{&map_, cfg_.pca, cfg_.w_roughness_cost})),
                 {band.poses[k].data(), band.poses[k + 1].data(), &band.dt[k]});
    }
    // The core already bounds v, omega, a at the flat-ground limits; where the ground
    // tilts, add the same terms at the corrected (tighter) limits.
    constexpr double kFlat = 1.0 - 1e-6;
    const double sv = std::sqrt(c.w_velocity), so = std::sqrt(c.w_omega);
    const double sa = std::sqrt(c.w_acceleration), sal = std::sqrt(c.w_alpha);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double fv = std::min(fv_[k], fv_[k + 1]), fw = std::min(fw_[k], fw_[k + 1]);
      if (fv > kFlat && fw > kFlat) continue;
      sink.add(new ceres::AutoDiffCostFunction<tt::VelocityTerm, 2, 3, 3, 1>(
                   new tt::VelocityTerm{sv, so, c.v_max * fv, c.v_max_backwards * fv, c.omega_max * fw, eps}),
               {band.poses[k].data(), band.poses[k + 1].data(), &band.dt[k]});
    }
    for (std::size_t k = 0; k + 2 < n; ++k) {
      const double fv = std::min({fv_[k], fv_[k + 1], fv_[k + 2]});
      const double fw = std::min({fw_[k], fw_[k + 1], fw_[k + 2]});
      if (fv > kFlat && fw > kFlat) continue;
      sink.add(
          new ceres::AutoDiffCostFunction<tt::AccelerationTerm, 2, 3, 3, 3, 1, 1>(
              new tt::AccelerationTerm{sa, sal, c.a_max * fv, c.alpha_max * fw, eps}),
          {band.poses[k].data(), band.poses[k + 1].data(), band.poses[k + 2].data(), &band.dt[k], &band.dt[k + 1]});
    }
    if (!cfg_.gravity_acc_bounds && !cfg_.curvature_bound) return;
    uneven_terms::DynamicBounds b = bounds();
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (alm) {
        b.mu_lat = mu_lat_[k];
        b.mu_curv = mu_curv_[k];
      }
      sink.add(new LastEvaluation(uneven_terms::segment_cost(map_, cfg_.pca, b)),
               {band.poses[k].data(), band.poses[k + 1].data(), &band.dt[k]});
    }
    if (!cfg_.gravity_acc_bounds) return;
    for (std::size_t k = 0; k + 2 < n; ++k) {
      if (alm) b.mu_lon = mu_lon_[k + 1];
      sink.add(
          new LastEvaluation(uneven_terms::longitudinal_cost(map_, cfg_.pca, b)),
          {band.poses[k].data(), band.poses[k + 1].data(), band.poses[k + 2].data(), &band.dt[k], &band.dt[k + 1]});
    }
  }

 private:
  uneven_terms::DynamicBounds bounds() const {
    uneven_terms::DynamicBounds b;
    b.sw = std::sqrt(cfg_.w_dynamics);
    b.gravity = cfg_.gravity;
    b.a_lon_max = cfg_.a_lon_max;
    b.a_lat_max = cfg_.a_lat_max;
    b.curvature_max = cfg_.curvature_max;
    b.curvature_delta = cfg_.curvature_delta;
    b.eps = cfg_.teb.penalty_epsilon;
    b.gravity_acc = cfg_.gravity_acc_bounds;
    b.curvature = cfg_.curvature_bound;
    if (cfg_.constraint_method == ConstraintMethod::kAlm) {
      b.alm = true;
      b.rho = rho_dynamics_;
    }
    return b;
  }

  // ALM's dual step (alm_traj_opt.h updateDualVars): mu <- max(0, mu + rho g) for every
  // constraint, then rho <- min((1 + gamma) rho, beta rho_0). The first call starts at
  // mu = 0 and rho_0 = the penalty weight of the same term (w_dynamics, w_terrain: the
  // original's rho 1 acts on constraints it rescales to comparable size first). The core
  // calls prepare() after resizing the band, so the constraints are evaluated on the
  // resized solution of the last inner solve, and each new pose takes the multipliers
  // of the previous band's pose nearest to it.
  void update_multipliers(const Band& band) {
    const std::size_t n = band.size();
    if (!alm_started_) {
      alm_started_ = true;
      rho_dynamics_ = cfg_.w_dynamics;
      rho_terrain_ = cfg_.w_terrain;
      for (auto* m : {&mu_lon_, &mu_lat_, &mu_curv_, &mu_cos_, &mu_sigma_}) m->assign(n, 0.0);
      remember(band);
      return;
    }
    std::vector<std::size_t> from(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < old_xy_.size(); ++j) {
        const double d = std::hypot(band.poses[k][0] - old_xy_[j][0], band.poses[k][1] - old_xy_[j][1]);
        if (d < best) best = d, from[k] = j;
      }
    }
    const auto remap = [&](std::vector<double>& mu) {
      std::vector<double> out(n);
      for (std::size_t k = 0; k < n; ++k) out[k] = mu[from[k]];
      mu = std::move(out);
    };
    for (auto* m : {&mu_lon_, &mu_lat_, &mu_curv_, &mu_cos_, &mu_sigma_}) remap(*m);
    const auto step = [](double& mu, double rho, double g) { mu = std::max(0.0, mu + rho * g); };
    const AttitudeFunctor att_of{&map_, cfg_.pca};
    const uneven_terms::DynamicBounds b = bounds();
    for (std::size_t k = 0; k < n; ++k) {
      const double* p = band.poses[k].data();
      const TerrainSe3 t = terrain_pca(map_, {p[0], p[1], p[2]}, cfg_.pca);
      if (t.ok) {
        step(mu_cos_[k], rho_terrain_, cfg_.cos_xi_min + cfg_.cos_xi_margin - t.cos_xi());
        step(mu_sigma_[k], rho_terrain_, t.sigma - (cfg_.sigma_max - cfg_.sigma_margin));
      }
      if (k + 1 < n) {
        double mid[3], att[5], ay, kappa;
        segment_mid(p, band.poses[k + 1].data(), mid);
        att_of(mid, att);
        segment_values(p, band.poses[k + 1].data(), &band.dt[k], att, b, &ay, &kappa);
        if (cfg_.gravity_acc_bounds) step(mu_lat_[k], rho_dynamics_, std::abs(ay) - (cfg_.a_lat_max - b.eps));
        if (cfg_.curvature_bound) step(mu_curv_[k], rho_dynamics_, std::abs(kappa) - (cfg_.curvature_max - b.eps));
      }
      if (k >= 1 && k + 1 < n && cfg_.gravity_acc_bounds) {
        double att[5], ax;
        att_of(p, att);
        const double g = longitudinal_g(band.poses[k - 1].data(), p, band.poses[k + 1].data(), &band.dt[k - 1],
                                        &band.dt[k], att, b, &ax);
        step(mu_lon_[k], rho_dynamics_, g);
      }
    }
    rho_dynamics_ = std::min((1.0 + cfg_.alm_gamma) * rho_dynamics_, cfg_.alm_beta * cfg_.w_dynamics);
    rho_terrain_ = std::min((1.0 + cfg_.alm_gamma) * rho_terrain_, cfg_.alm_beta * cfg_.w_terrain);
    remember(band);
  }
  void remember(const Band& band) {
    old_xy_.clear();
    for (const auto& p : band.poses) old_xy_.push_back({p[0], p[1]});
  }

  const TerrainMap& map_;
  const UnevenConfig& cfg_;
  std::vector<double> fv_, fw_;
  bool alm_started_ = false;
  double rho_dynamics_ = 1.0, rho_terrain_ = 1.0;
  std::vector<double> mu_lon_, mu_lat_, mu_curv_, mu_cos_, mu_sigma_;  // per pose (segment k: its first pose)
  std::vector<std::array<double, 2>> old_xy_;
};

}  // namespace

namespace uneven_terms {

ceres::CostFunction* longitudinal_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b) {
  return new ceres::AutoDiffCostFunction<LongitudinalTerm, 1, 3, 3, 3, 1, 1>(new LongitudinalTerm(map, pca, b));
}

ceres::CostFunction* segment_cost(const TerrainMap& map, const TerrainPcaConfig& pca, const DynamicBounds& b) {
  return new ceres::AutoDiffCostFunction<SegmentTerm, 2, 3, 3, 1>(new SegmentTerm(map, pca, b));
}

}  // namespace uneven_terms

const std::vector<std::pair<ConstraintMethod, std::string>>& constraint_method_names() {
  static const std::vector<std::pair<ConstraintMethod, std::string>> names = {{ConstraintMethod::kPenalty, "penalty"},
                                                                              {ConstraintMethod::kAlm, "alm"}};
  return names;
}

void UnevenConfig::fields(settings::Visitor& v) {
  using settings::above;
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto below_one = [](std::string doc) {
    settings::Spec s = closed("", 0, 1, std::move(doc));
    s.hi_open = true;
    return s;
  };
  teb.fields(v);
  pca.fields(v);
  v.number("cos_xi_min", cos_xi_min, below_one("tilt bound: cos(xi) >= cos_xi_min under the footprint"));
  v.number("sigma_max", sigma_max,
           above("", 0, inf, "roughness bound: PCA sigma <= sigma_max (sigma_form ratio: no unit; rms: m)"));
  v.number("cos_xi_margin", cos_xi_margin, below_one("tilt hinge margin: penalised from cos_xi_min + margin down"));
  v.number("sigma_margin", sigma_margin,
           closed("", 0, inf, "roughness hinge margin: penalised from sigma_max - margin up (< sigma_max, its unit)"));
  v.number("w_terrain", w_terrain, closed("", 0, inf, "weight of the two terrain hinges"));
  v.flag("gravity_acc_bounds", gravity_acc_bounds,
         settings::described("bound the gravity-augmented accelerations |a_lon/cos + g sin(pitch)| <= a_lon_max and "
                             "|a_lat/cos + g sin(roll)| <= a_lat_max (the original's)"));
  v.number("a_lon_max", a_lon_max, above("m/s^2", 0, inf, "bound on |a_lon / cos(varphi_x) + g sin(phi_x)|"));
  v.number("a_lat_max", a_lat_max, above("m/s^2", 0, inf, "bound on |a_lat / cos(varphi_y) + g sin(phi_y)|"));
  v.number("gravity", gravity, closed("m/s^2", 0, 100, "g in the two acceleration bounds"));
  v.flag("curvature_bound", curvature_bound,
         settings::described("bound |omega/cos(xi)| / sqrt((v/cos(varphi_x))^2 + curvature_delta) <= curvature_max "
                             "(the original's)"));
  v.number("curvature_max", curvature_max, above("1/m", 0, inf, "curvature bound"));
  v.number("curvature_delta", curvature_delta,
           above("m^2/s^2", 0, inf, "added to the squared speed in the curvature bound: finite at rest"));
  v.number("w_dynamics", w_dynamics, closed("", 0, inf, "weight of the acceleration and curvature hinges"));
  v.number("w_roughness_cost", w_roughness_cost,
           closed("1/s", 0, inf, "weight of the roughness cost w * integral of sigma^2 dt (the original's rho_ter: 10)"));
  settings::enumeration(v, "constraint_method", constraint_method, constraint_method_names(),
                        settings::described("the original's bounds (acceleration, curvature, tilt, roughness) as "
                                            "penalty hinges or by an augmented Lagrangian over the outer iterations"));
  v.number("alm_gamma", alm_gamma,
           closed("", 0, inf, "constraint_method alm: rho grows by the factor 1 + alm_gamma per outer iteration"));
  v.number("alm_beta", alm_beta,
           closed("", 1, inf, "constraint_method alm: rho is capped at alm_beta times its start (the term's weight)"));
  v.number("goal_margin", goal_margin, closed("m", 0, inf, "a goal outside the local map is clamped this far inside"));
  v.number("subgoal_reach_m", subgoal_reach_m,
           above("m", 0, inf, "replan for the next sub-goal this close to a clamped end"));
  v.number("goal_search_m", goal_search_m,
           closed("m", 0, inf, "target only: a clamped goal the front end rejects moves to a free sample this near"));
  v.flag("prior_map", prior_map,
         settings::described("target only: plan once on the prior global map (the original's); false: replan on "
                             "the local map"));
  v.group("front", [this](settings::Visitor& g) { front.fields(g); });
}

void UnevenConfig::set(const std::string& key, const std::string& value) {
  if (key == "front.preset") {
    UnevenConfig copy = *this;
    copy.front = HybridAStarConfig::preset(value, "uneven.front");
    try {
      copy.validate();
    } catch (const InputError& e) {
      throw InputError("<cli>", e.field(), e.rule());
    }
    *this = copy;
    return;
  }
  const auto [k, v] = teb_setting_alias(key, value, "uneven.");
  settings::set_validated(*this, k, v, "uneven.");
}

void UnevenConfig::validate() const {
  teb.validate("uneven");
  settings::validate(settings::of(*this), "<config>", "uneven.");
  if (!(sigma_margin < sigma_max)) {
    std::ostringstream s;
    s << "= " << sigma_margin << ": must be < sigma_max (" << sigma_max << ")";
    throw InputError("<config>", "uneven.sigma_margin", s.str());
  }
  front.validate("uneven.front");
}

UnevenPlanner::UnevenPlanner(const RobotSpec& robot, const UnevenConfig& config)
    : robot_(robot),
      cfg_((config.validate(), config)),
      core_(config.teb),
      astar_(std::make_unique<HybridAStar>(robot, config.front)) {}

UnevenPlanner::~UnevenPlanner() = default;

void UnevenPlanner::reset() {
  core_.reset();
  stored_ = {};
  front_ = {};
  subgoal_ = false;
  plans_made_ = kept_plans_ = 0;
}

TimedTrajectory UnevenPlanner::retimed(double t) const {
  TimedTrajectory out;
  const double elapsed = std::max(0.0, t - t_plan_);
  out.poses.push_back(stored_.at_time(elapsed));
  double tau = 0.0, prev = elapsed;
  for (std::size_t k = 0; k + 1 < stored_.poses.size(); ++k) {
    tau += stored_.dt[k];
    if (tau <= elapsed + 1e-6) continue;
    out.poses.push_back(stored_.poses[k + 1]);
    out.dt.push_back(tau - prev);
    prev = tau;
  }
  if (out.poses.size() == 1) {  // ran out: rest at the end
    out.poses.push_back(out.poses.front());
    out.dt.push_back(0.1);
  }
  return out;
}

PlanResult UnevenPlanner::plan(const PlanningProblem& pb) {
  if (auto bad = baseline_util::check_problem(pb)) return *bad;
  const bool goal_moved = std::hypot(pb.goal_x - goal_x_, pb.goal_y - goal_y_) > cfg_.teb.goal_jump;
  bool need = stored_.empty() || goal_moved;
  if (!need && subgoal_) {
    const Pose2& end = stored_.poses.back();
    const double d = std::hypot(end.x - pb.state.pose.x, end.y - pb.state.pose.y);
    need = d < cfg_.subgoal_reach_m || pb.state.t - t_plan_ >= stored_.duration();
  }
  if (!need) {
    PlanResult res;
    res.status = PlanStatus::kOk;
    res.trajectory = retimed(pb.state.t);
    return res;
  }
  // The next sub-goal's plan may fail where the current one still leads on (the front
  // end's footprint test is stricter than the band's clearance, so a robot passing a
  // tree can be an infeasible start for a moment): keep driving the stored plan and
  // try again at the next call, as long as it lasts and the goal is the same.
  const TimedTrajectory kept = stored_;
  const GlobalPath kept_front = front_;
  const double kept_t = t_plan_;
  const bool kept_subgoal = subgoal_;
  PlanResult res = plan_new(pb);
  if (res.status != PlanStatus::kOk && !goal_moved && !kept.empty() && pb.state.t - kept_t < kept.duration()) {
    stored_ = kept;
    front_ = kept_front;
    t_plan_ = kept_t;
    subgoal_ = kept_subgoal;
    ++kept_plans_;
    res.status = PlanStatus::kOk;
    res.message.clear();
    res.trajectory = retimed(pb.state.t);
  }
  return res;
}

PlanResult UnevenPlanner::plan_new(const PlanningProblem& pb) {
  PlanResult res;
  stored_ = {};
  front_ = {};
  core_.reset();
  const Pose2& robot = pb.state.pose;
  const bool has_path = pb.global_path && pb.global_path->poses.size() >= 2;
  // Target only with the prior map: the whole plan on it, once (the goal lies inside it,
  // so nothing is clamped and the plan is no sub-goal's).
  const TerrainMap& map = cfg_.prior_map && pb.prior_map && !has_path ? *pb.prior_map : *pb.map;
  const auto lg = baseline_util::clamp_goal_to_map(map, robot, pb.goal_x, pb.goal_y, pb.goal_yaw, cfg_.goal_margin,
                                                   RobotModel::from_robot(robot_));
  Pose2 goal = lg.goal;
  std::vector<Pose2> pts{robot};
  if (has_path) {
    // The global path's part inside the map (goal_margin from its edge), from the
    // sample nearest the robot on.
    const auto& gp = pb.global_path->poses;
    const GridGeometry& g = map.geometry();
    const double m = std::min({cfg_.goal_margin, 0.5 * g.size_x() - 1e-6, 0.5 * g.size_y() - 1e-6});
    const auto inside = [&](const Pose2& p) {
      return p.x >= g.origin_x + m && p.x <= g.x_max() - m && p.y >= g.origin_y + m && p.y <= g.y_max() - m;
    };
    std::size_t i0 = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < gp.size(); ++i) {
      const double d = std::hypot(gp[i].x - robot.x, gp[i].y - robot.y);
      if (d < best) best = d, i0 = i;
    }
    std::size_t i1 = i0;
    while (i1 + 1 < gp.size() && inside(gp[i1 + 1])) ++i1;
    for (std::size_t i = i0 + 1; i <= i1; ++i) pts.push_back(gp[i]);
    subgoal_ = i1 + 1 < gp.size();
    if (pts.size() < 2) pts.push_back(goal);
    goal = {pts.back().x, pts.back().y, subgoal_ ? pts.back().yaw : pb.goal_yaw.value_or(pts.back().yaw)};
  } else {
    // A clamped goal is only a point on the way: where it is blocked (Hybrid A*'s goal
    // test, or this planner's own tilt and roughness bounds), a free point near it
    // serves. A few candidates, since the front end's steep-cell layer is its own.
    std::vector<Pose2> goals{goal};
    if (lg.clamped) {
      // Hybrid A*'s blocked layer grows each tree by its slope window (the plane fit
      // straddles the trunk), hence that window on top of its half-width test.
      const double need = 0.5 * robot_.body_width + cfg_.front.slope_window_m + cfg_.front.collision_margin_m +
                          2.0 * map.geometry().resolution;
      const auto free = [&](double x, double y) {
        if (!map.contains(x, y) || !(map.clearance(x, y) > need)) return false;
        const TerrainSe3 t = terrain_pca(map, {x, y, std::atan2(y - robot.y, x - robot.x)}, cfg_.pca);
        return t.ok && t.cos_xi() >= cfg_.cos_xi_min && t.sigma <= cfg_.sigma_max;
      };
      auto c = baseline_util::free_goal_candidates(map, robot, goal, cfg_.goal_margin, cfg_.goal_search_m, 4, free);
      if (!c.empty()) goals = std::move(c);
    }
    GlobalPlanResult fr;
    for (const Pose2& candidate : goals) {
      fr = astar_->plan(map, robot, candidate.x, candidate.y);
      if (fr.status != PlanStatus::kInfeasibleStart) break;
    }
    if (fr.status != PlanStatus::kOk) {
      res.status = fr.status;
      res.message = "front end (Hybrid A*): " + fr.message;
      return res;
    }
    for (std::size_t i = 1; i < fr.path.poses.size(); ++i) pts.push_back(fr.path.poses[i]);
    subgoal_ = lg.clamped;
    goal.x = pts.back().x;
    goal.y = pts.back().y;
  }
  front_ = resample_path(pts, 0.1);
  const bool yaw_fixed = pb.goal_yaw.has_value() && !subgoal_;

  // The band starts on the front-end path, poses v_max * dt_ref apart, timed by a
  // trapezoidal profile inside the limits (as the core's LineToGoal).
  const TebConfig& c = cfg_.teb;
  const GlobalPath coarse = resample_path(pts, c.v_max * c.dt_ref);
  Band band;
  for (const auto& p : coarse.poses) band.poses.push_back({p.x, p.y, p.yaw});
  if (band.poses.size() < 2) band.poses.push_back({goal.x, goal.y, goal.yaw});
  band.poses.front() = {robot.x, robot.y, robot.yaw};
  if (yaw_fixed) band.poses.back()[2] = goal.yaw;
  const double total = coarse.length();
  const double vc = c.v_max - c.penalty_epsilon, ac = c.a_max - c.penalty_epsilon;
  const double v0 = std::clamp(pb.state.v, 0.0, vc);
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < band.poses.size(); ++k) {
    const double ds = std::hypot(band.poses[k + 1][0] - band.poses[k][0], band.poses[k + 1][1] - band.poses[k][1]);
    const double sm = s + 0.5 * ds;
    const double v =
        std::min({vc, std::sqrt(v0 * v0 + 2.0 * ac * sm), std::sqrt(2.0 * ac * std::max(0.0, total - sm))});
    band.dt.push_back(std::max(0.05, ds / std::max(v, 1e-3)));
    s += ds;
  }
  core_.band() = band;

  PlanningProblem local = pb;
  local.map = &map;
  local.global_path = &front_;
  UnevenHook hook(map, cfg_);
  const TebSolveInfo info = core_.optimise(local, yaw_fixed, &hook);
  res.iterations = info.lm_iterations;
  if (info.numerical_failure) {
    res.status = PlanStatus::kNumericalFailure;
    res.message = "the optimisation produced a non-finite band";
    return res;
  }
  stored_ = core_.band().to_trajectory();
  t_plan_ = pb.state.t;
  goal_x_ = pb.goal_x;
  goal_y_ = pb.goal_y;
  ++plans_made_;
  res.status = PlanStatus::kOk;
  res.trajectory = retimed(pb.state.t);
  return res;
}

}  // namespace capbench
