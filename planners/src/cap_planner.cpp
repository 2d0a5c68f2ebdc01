#include "capbench/planners/cap_planner.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <limits>

#include "capbench/planners/cap_terms.hpp"
#include "capbench/planners/local_goal.hpp"
#include "capbench/planners/se2_to_se3.hpp"
#include "capbench/planners/stability.hpp"
#include "capbench/planners/teb_terms.hpp"
#include "capbench/planners/traversable_orientation.hpp"
#include "capbench/worlds/error.hpp"
#include "capbench/worlds/safety.hpp"
#include "capbench/worlds/settings.hpp"
#include "capbench/worlds/yaml_reader.hpp"

namespace capbench {

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Eigen::Vector3d PoseNormal::operator()(double x, double y, double yaw) const {
  if (!contacts_) return field_->normal_at(x, y);
  return map_se2_to_se3({x, y, yaw}, *field_, *contacts_).normal;
}

TiltExcessCost::TiltExcessCost(const PoseNormal& normal, double xi_none, double s, TiltGradient gradient)
    : normal_(normal),
      xi_none_(xi_none),
      s_(s),
      step_(0.5 * normal.field().geometry().resolution),
      yaw_step_(normal.heading_dependent()
                    ? step_ / (0.5 * std::hypot(normal.contacts().w, normal.contacts().l))
                    : 0.0),
      analytic_(gradient == TiltGradient::kAnalytic && !normal.heading_dependent()) {}

namespace {

double tilt_of(const Eigen::Vector3d& n) { return std::acos(std::clamp(n.z(), -1.0, 1.0)); }

}  // namespace

double TiltExcessCost::tilt(double x, double y, double yaw) const { return tilt_of(normal_(x, y, yaw)); }

bool TiltExcessCost::Evaluate(double const* const* p, double* r, double** jac) const {
  const double x = p[0][0], y = p[0][1], yaw = p[0][2];
  const bool want_j = jac && jac[0];
  const bool by_yaw = normal_.heading_dependent();
  // LM evaluates each accepted point twice (the bounded line search's gradient, then
  // the next iteration's Jacobian): the last evaluation is kept and reused when the
  // point repeats. Ceres evaluates serially here (num_threads = 1).
  if (!(memo_valid_ && x == memo_x_ && y == memo_y_ && (!by_yaw || yaw == memo_yaw_) &&
        (memo_has_j_ || !want_j))) {
    if (analytic_) return evaluate_analytic(x, y, want_j, r, jac);
    // The Kriged normal's stencil shares its axes: the points off x share y's, and
    // those off y share x's (the same values as separate queries, with fewer exponentials).
    const GroundNormalField& f = normal_.field();
    GroundNormalField::Axis ax, ay;
    if (!by_yaw) ax = f.axis_x(x), ay = f.axis_y(y);
    const double e = (by_yaw ? tilt(x, y, yaw) : tilt_of(f.normal_at(ax, ay))) - xi_none_;
    memo_r_ = e > 0.0 ? s_ * e : 0.0;
    memo_j_[0] = memo_j_[1] = memo_j_[2] = 0.0;
    memo_has_j_ = want_j;
    if (want_j && e > 0.0) {
      // Central differences of the tilt, step half a cell, which average over the jumps
      // of the Kriged normal's derivative at cell borders (the contact plane's only way).
      if (by_yaw) {
        memo_j_[0] = s_ * (tilt(x + step_, y, yaw) - tilt(x - step_, y, yaw)) / (2.0 * step_);
        memo_j_[1] = s_ * (tilt(x, y + step_, yaw) - tilt(x, y - step_, yaw)) / (2.0 * step_);
        // The contact plane turns with the heading; the Kriged normal does not (0).
        memo_j_[2] = s_ * (tilt(x, y, yaw + yaw_step_) - tilt(x, y, yaw - yaw_step_)) / (2.0 * yaw_step_);
      } else {
        const double tx_p = tilt_of(f.normal_at(f.axis_x(x + step_), ay));
        const double tx_m = tilt_of(f.normal_at(f.axis_x(x - step_), ay));
        memo_j_[0] = s_ * (tx_p - tx_m) / (2.0 * step_);
        const double ty_p = tilt_of(f.normal_at(ax, f.axis_y(y + step_)));
        const double ty_m = tilt_of(f.normal_at(ax, f.axis_y(y - step_)));
        memo_j_[1] = s_ * (ty_p - ty_m) / (2.0 * step_);
      }
    }
    memo_x_ = x, memo_y_ = y, memo_yaw_ = yaw, memo_valid_ = true;
  }
  r[0] = memo_r_;
  if (want_j) jac[0][0] = memo_j_[0], jac[0][1] = memo_j_[1], jac[0][2] = memo_j_[2];
  return true;
}

bool TiltExcessCost::evaluate_analytic(double x, double y, bool want_j, double* r, double** jac) const {
  // d acos(n_z) = -d n_z / sin(xi), sin(xi) = |n.xy| for the unit normal; the tilt is
  // above xi_none > 0 wherever the Jacobian is taken, so sin(xi) > 0 there.
  const GroundNormalField& f = normal_.field();
  memo_j_[0] = memo_j_[1] = memo_j_[2] = 0.0;
  memo_has_j_ = want_j;
  memo_x_ = x, memo_y_ = y, memo_yaw_ = 0.0, memo_valid_ = true;
  if (want_j) {
    const GroundNormalField::NormalGradient g = f.normal_gradient(x, y);
    const double e = tilt_of(g.n) - xi_none_;
    memo_r_ = e > 0.0 ? s_ * e : 0.0;
    const double sin_xi = std::hypot(g.n.x(), g.n.y());
    if (e > 0.0 && sin_xi > 0.0) {
      memo_j_[0] = -s_ * g.dx.z() / sin_xi;
      memo_j_[1] = -s_ * g.dy.z() / sin_xi;
    }
    jac[0][0] = memo_j_[0], jac[0][1] = memo_j_[1], jac[0][2] = 0.0;
  } else {
    const double e = tilt_of(f.normal_at(x, y)) - xi_none_;
    memo_r_ = e > 0.0 ? s_ * e : 0.0;
  }
  r[0] = memo_r_;
  return true;
}

bool SegmentTiltExcessCost::Evaluate(double const* const* p, double* r, double** jac) const {
  // The midpoint's heading as CapsizeHook classifies the midpoint (the mean heading the
  // short way round): d mid / d a.yaw = d mid / d b.yaw = 1/2 away from the seam.
  const double m[3] = {0.5 * (p[0][0] + p[1][0]), 0.5 * (p[0][1] + p[1][1]),
                       p[0][2] + 0.5 * wrap_angle(p[1][2] - p[0][2])};
  const double* mp = m;
  double jm[3] = {0.0, 0.0, 0.0};
  double* jmp = jm;
  if (!point_.Evaluate(&mp, r, jac ? &jmp : nullptr)) return false;
  if (jac) {
    for (int i = 0; i < 2; ++i) {
      if (!jac[i]) continue;
      jac[i][0] = 0.5 * jm[0];
      jac[i][1] = 0.5 * jm[1];
      jac[i][2] = 0.5 * jm[2];
    }
  }
  return true;
}

const PoseHeights::Point& PoseHeights::at(std::size_t k, double x, double y) const {
  Point& p = p_[k];
  if (!(p.valid && p.x == x && p.y == y)) {
    const GroundNormalField::Sample s = field_.at(x, y);
    p = Point{true, x, y, s.z, -s.normal.x() / s.normal.z(), -s.normal.y() / s.normal.z()};
  }
  return p;
}

bool SegmentRiseCost::Evaluate(double const* const* p, double* r, double** jac) const {
  const double *a = p[0], *b = p[1];
  const PoseHeights::Point& ha = h_.at(k_, a[0], a[1]);
  const PoseHeights::Point& hb = h_.at(k_ + 1, b[0], b[1]);
  const double dx = b[0] - a[0], dy = b[1] - a[1], dz = hb.z - ha.z;
  const double len = std::sqrt(dx * dx + dy * dy + 1e-12);
  const double u = std::abs(dz) / len;
  const double e = std::atan(u) - xi_none_;
  r[0] = e > 0.0 ? s_ * e : 0.0;
  if (!jac) return true;
  for (int i = 0; i < 2; ++i)
    if (jac[i]) jac[i][0] = jac[i][1] = jac[i][2] = 0.0;
  if (e <= 0.0) return true;
  // d beta = (sign(dz) d dz / len - |dz| d len / len^2) / (1 + u^2).
  const double k = s_ / ((1.0 + u * u) * len), sg = dz >= 0.0 ? 1.0 : -1.0;
  const double dl[2] = {dx / len, dy / len};  // d len / d b.xy = -d len / d a.xy
  const double ga[2] = {ha.dzdx, ha.dzdy}, gb[2] = {hb.dzdx, hb.dzdy};
  for (int c = 0; c < 2; ++c) {
    if (jac[0]) jac[0][c] = k * (-sg * ga[c] + u * dl[c]);
    if (jac[1]) jac[1][c] = k * (sg * gb[c] - u * dl[c]);
  }
  return true;
}

namespace {

// CAP's extension of the TEB core: f_theta per free pose, theta_c refreshed from the
// normal field each outer iteration.
class CapsizeHook final : public TebTermHook {
 public:
  CapsizeHook(const GroundNormalField& f, const RobotModel& m, const CapConfig& c)
      : model_(m),
        cfg_(c),
        normal_(c.normal == CapNormal::kContactPlane ? PoseNormal(f, m) : PoseNormal(f)),
        xi_none_(none_tilt(m, c.tip_margin)),
        s_excess_(std::sqrt(c.w_capsize * c.w_tilt_excess)),
        s_rise_(std::sqrt(c.w_capsize * c.w_segment_rise)),
        heights_(f) {}

  void prepare(const Band& band) override {
    heights_.resize(band.size());
    theta_c_.assign(band.size(), 0.0);
    kind_.assign(band.size(), 0);
    for (std::size_t k = 0; k < band.size(); ++k) {
      const auto& p = band.poses[k];
      classify(p[0], p[1], p[2], &kind_[k], &theta_c_[k]);
    }
    seg_theta_c_.assign(band.size() > 0 ? band.size() - 1 : 0, 0.0);
    seg_kind_.assign(seg_theta_c_.size(), 0);
    seg_rise_.assign(seg_theta_c_.size(), 0);
    if (s_rise_ > 0.0) {
      // The rise term goes to the segments that already rise within rise_watch of the
      // limit: LM moves poses a few decimetres per outer iteration, and a gentle
      // segment does not become a tunnel in one (the term is zero below the limit, so
      // this only saves its evaluations).
      for (std::size_t k = 0; k + 1 < band.size(); ++k) {
        const auto& a = band.poses[k];
        const auto& b = band.poses[k + 1];
        const double dz = heights_.at(k + 1, b[0], b[1]).z - heights_.at(k, a[0], a[1]).z;
        // (A zero-length segment gives atan(0 / 0) = NaN: not registered.)
        seg_rise_[k] = std::atan(std::abs(dz) / std::hypot(b[0] - a[0], b[1] - a[1])) > xi_none_ - cfg_.rise_watch;
      }
    }
    if (!cfg_.segment_terms) return;
    for (std::size_t k = 0; k + 1 < band.size(); ++k) {
      const auto& a = band.poses[k];
      const auto& b = band.poses[k + 1];
      classify(0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), a[2] + 0.5 * wrap_angle(b[2] - a[2]), &seg_kind_[k],
               &seg_theta_c_[k]);
    }
  }

  void add_terms(TermSink& sink, Band& band, std::size_t first, std::size_t last) override {
    const double sw = std::sqrt(cfg_.w_capsize);
    const double s_none = std::sqrt(cfg_.w_capsize * cfg_.none_penalty);
    for (std::size_t k = first; k <= last && k < band.size(); ++k) {
      if (kind_[k] == 2 && s_excess_ > 0.0)
        sink.add(new TiltExcessCost(normal_, xi_none_, s_excess_, cfg_.tilt_gradient), {band.poses[k].data()});
      if (kind_[k] == 0) continue;  // every heading traversable: f_theta = 0
      sink.add(new CapsizeCost({sw, theta_c_[k], kind_[k] == 2 ? s_none : 0.0}),
               {band.poses[k].data()});
    }
    // Segments with at least one free pose (a pose is free when first <= k <= last).
    for (std::size_t k = 0; k < seg_kind_.size(); ++k) {
      const bool free_a = k >= first && k <= last, free_b = k + 1 >= first && k + 1 <= last;
      if (!free_a && !free_b) continue;
      if (seg_rise_[k])
        sink.add(new SegmentRiseCost(heights_, k, xi_none_, s_rise_), {band.poses[k].data(), band.poses[k + 1].data()});
      if (seg_kind_[k] == 2 && s_excess_ > 0.0)
        sink.add(new SegmentTiltExcessCost(normal_, xi_none_, s_excess_, cfg_.tilt_gradient),
                 {band.poses[k].data(), band.poses[k + 1].data()});
      if (seg_kind_[k] == 0) continue;
      sink.add(new ceres::AutoDiffCostFunction<SegmentCapsizeTerm, 2, 3, 3>(
                   new SegmentCapsizeTerm{sw, seg_theta_c_[k], seg_kind_[k] == 2 ? s_none : 0.0}),
               {band.poses[k].data(), band.poses[k + 1].data()});
    }
  }

 private:
  // At (x, y) with heading yaw: kind 0 every heading traversable, 1 some, 2 none; and
  // theta_c, the centre of the traversable interval nearest yaw. The normal is
  // cap.normal's (PoseNormal); the contact plane is the one at yaw, the pose's heading
  // when the outer iteration starts, and its intervals are held with theta_c while LM
  // runs.
  void classify(double x, double y, double yaw, int* kind, double* theta_c) const {
    const TraversableOrientation to(normal_(x, y, yaw), model_, cfg_.tip_margin);
    *kind = to.all_traversable() ? 0 : (to.none_traversable() ? 2 : 1);
    *theta_c = to.theta_c(yaw);
  }

  const RobotModel& model_;
  const CapConfig& cfg_;
  PoseNormal normal_;  // cap.normal
  double xi_none_, s_excess_, s_rise_;
  PoseHeights heights_;
  std::vector<double> theta_c_;
  std::vector<int> kind_;
  std::vector<double> seg_theta_c_;  // per segment k -> k+1, at its midpoint
  std::vector<int> seg_kind_;
  std::vector<char> seg_rise_;  // segments near the rise limit at prepare(): get the rise term
};

}  // namespace

void CapConfig::fields(settings::Visitor& v) {
  using settings::closed;
  constexpr double inf = std::numeric_limits<double>::infinity();
  v.choice("preset", preset_name, preset_names(),
           settings::described("the settings the others start from: capbench's CAP or the paper's form"));
  teb.fields(v);
  v.number("w_capsize", w_capsize, closed("1/rad^2", 0, inf, "gamma_Theta of Eq. 19: weight of f_theta"));
  v.number("none_penalty", none_penalty,
           closed("rad^2", 0, inf, "added to f_theta where no heading is traversable"));
  v.number("tip_margin", tip_margin,
           closed("rad", 0, 0.5, "stability reserve of the traversable-orientation test (0: the paper's Eq. 8)"));
  v.number("w_tilt_excess", w_tilt_excess,
           closed("1/rad^2", 0, inf, "tilt beyond the none-traversable limit, times w_capsize (0: off)"));
  v.number("w_segment_rise", w_segment_rise,
           closed("1/rad^2", 0, inf, "segment pitch beyond the none-traversable limit, times w_capsize (0: off)"));
  v.number("rise_watch", rise_watch,
           closed("rad", 0, 1.5, "segments rising within this of the limit get the segment rise term"));
  v.flag("segment_terms", segment_terms,
         settings::described("f_theta and the tilt excess also at every segment's midpoint"));
  settings::enumeration(v, "normal", normal, cap_normal_names(),
                        settings::described("the ground normal f_theta and the tilt excess read: the Kriged "
                                            "normal at the pose centre, or the plane of the four contacts at "
                                            "the pose's heading (Eq. 9)"));
  settings::enumeration(v, "tilt_gradient", tilt_gradient, tilt_gradient_names(),
                        settings::described("the tilt-excess term's Jacobian: central differences half a cell "
                                            "wide, or the Kriged normal's exact derivative (the contact plane is "
                                            "always differenced)"));
  goal.fields(v);
  gnf.fields(v);
  v.choice("model", model, {"contact", "paper"},
           settings::described("robot model [w, l, h]: the contact rectangle or the paper's body size"));
  homotopy.fields(v);
}

const std::vector<std::pair<CapNormal, std::string>>& cap_normal_names() {
  static const std::vector<std::pair<CapNormal, std::string>> names{{CapNormal::kKriged, "kriged"},
                                                                     {CapNormal::kContactPlane, "contact_plane"}};
  return names;
}

const std::vector<std::pair<TiltGradient, std::string>>& tilt_gradient_names() {
  static const std::vector<std::pair<TiltGradient, std::string>> names{{TiltGradient::kDifference, "difference"},
                                                                        {TiltGradient::kAnalytic, "analytic"}};
  return names;
}

std::vector<std::string> CapConfig::keys() {
  CapConfig c;
  return settings::keys(settings::of(c), "");
}

void CapConfig::validate() const {
  teb.validate("cap");
  settings::validate(settings::of(*this), "<config>", "cap.");
}

CapConfig CapConfig::preset(const std::string& name) {
  CapConfig c;
  if (name == "capbench") return c;
  if (name == "paper") {
    c.preset_name = name;
    c.teb.w_velocity = 2.0;
    c.teb.w_acceleration = 1.0;
    c.tip_margin = 0.0;
    c.w_tilt_excess = 0.0;
    c.w_segment_rise = 0.0;
    c.normal = CapNormal::kContactPlane;
    return c;
  }
  throw InputError("<cli>", "cap.preset", "unknown preset '" + excerpt(name) + "' (known: capbench, paper)");
}

void CapConfig::set(const std::string& key, const std::string& value) {
  if (key == "preset") {
    *this = preset(value);
    return;
  }
  const auto [k, v] = teb_setting_alias(key, value, "cap.");
  settings::set_validated(*this, k, v, "cap.");
}

CapConfig CapConfig::from_yaml(const YamlReader& r) {
  CapConfig c;
  settings::read_yaml(r, settings::of(c));
  r.finish();
  try {
    c.validate();
  } catch (const InputError& e) {
    throw InputError(r.file(), e.field(), e.rule(), r.line());
  }
  return c;
}

TebConfig cap_teb_defaults() {
  TebConfig t;
  t.solver = TebSolver::kBandLm;
  return t;
}

double none_tilt(const RobotModel& m, double tip_margin) {
  return std::atan(0.5 * std::hypot(m.w, m.l) / m.h) - tip_margin;
}

CapPlanner::CapPlanner(const RobotModel& model, const CapConfig& config)
    : model_(model), cfg_((config.validate(), config)), homotopy_((model.validate(), config.teb), config.homotopy) {}

void CapPlanner::reset() {
  homotopy_.reset();
  diag_.clear();
}

PlanResult CapPlanner::plan(const PlanningProblem& pb) {
  PlanResult res;
  diag_.clear();
  field_ms_ = solve_ms_ = 0.0;
  if (auto bad = check_problem(pb)) return *bad;

  const auto t0 = std::chrono::steady_clock::now();
  const GroundNormalField field(*pb.map, cfg_.gnf);
  field_ms_ = ms_since(t0);

  const LocalGoal lg = choose_local_goal(pb, cfg_.goal, model_);
  local_goal_ = lg.goal;
  goal_clamped_ = lg.clamped;
  const bool yaw_fixed = lg.heading_fixed;

  const auto t1 = std::chrono::steady_clock::now();
  CapsizeHook hook(field, model_, cfg_);
  // One band, or one per homotopy class, each optimised with the hook; the cheapest kept.
  const TebSolveInfo info = homotopy_.plan(pb, local_goal_, yaw_fixed, lg.way, cfg_.w_capsize > 0.0 ? &hook : nullptr);
  solve_ms_ = ms_since(t1);
  res = homotopy_.result(pb, info);
  if (res.status != PlanStatus::kOk) return res;

  double t = 0.0;
  const auto& poses = res.trajectory.poses;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (k > 0) t += res.trajectory.dt[k - 1];
    const Pose3 p3 = map_se2_to_se3(poses[k], field, model_);
    // H as Eq. 8 defines it (no margin): the static truth, not the planner's reserve.
    const TraversableOrientation to(p3.normal, model_);
    diag_.push_back(
        {t, p3.p.z(), p3.roll, p3.pitch, to.H(poses[k].yaw), stability_margin(p3.normal, poses[k].yaw, model_)});
  }
  return res;
}

}  // namespace capbench
