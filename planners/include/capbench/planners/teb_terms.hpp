#pragma once
// The cost functors of the timed elastic band, templated for Ceres' automatic
// differentiation: the terms CAP shares with TEB. The paper (equations numbered in the
// order of cap-paper.tex) writes the band's velocities and accelerations as Eq. 17, the
// constrained problem as Eq. 18 (\label{eq: teb_opt}: dT >= 0, kinematics kappa = 0,
// velocity and acceleration bounds, theta in Theta) and its penalty form as Eq. 19
// (\label{eq: graph_opt}): sum gamma_T dT^2 + gamma_Theta f_Theta + gamma_kappa f_kappa
// + gamma_u f_u. f_Theta (Eq. 20) and CAP's other terrain terms are in cap_terms.hpp.
// Every residual is sqrt(weight) * penalty, so Ceres' cost 1/2 sum r^2 is the weighted
// squared penalty of TEB. Hinges are linear with margin
// epsilon: a bound b is penalised from b - epsilon on (TEB's penaltyBoundToInterval).
// Header-only so the TEB baseline can reuse the terms; it needs Ceres on the include
// path (link Ceres::ceres).
#include <ceres/ceres.h>

#include <cmath>
#include <cstddef>
#include <vector>

namespace capbench::teb_terms {

template <typename T>
T wrap(const T& a) {
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(a), cos(a));
}

// max(0, |x| - (bound - eps)).
template <typename T>
T hinge_abs(const T& x, double bound, double eps) {
  const T ax = x < T(0) ? -x : x;
  const T e = ax - T(bound - eps);
  return e > T(0) ? e : T(0);
}

// max(0, (bound + eps) - x): x must stay above bound.
template <typename T>
T hinge_below(const T& x, double bound, double eps) {
  const T e = T(bound + eps) - x;
  return e > T(0) ? e : T(0);
}

// TEB's smooth direction sign of a segment: fast_sigmoid(100 proj) = 100 proj / (1 +
// |100 proj|) of the projection `proj` [m] of the segment on the first pose's heading
// (teb_local_planner misc.h fast_sigmoid, edge_velocity.h).
template <typename T>
T smooth_sign(const T& proj) {
  const T x = T(100) * proj;
  return x / (T(1) + (x < T(0) ? -x : x));
}

// Signed forward speed and yaw rate of the segment a -> b over dt: |ds| / dt with the
// sign of the motion along a's heading (TEB's convention). smooth = false: the hard sign
// (capbench's default); true: |ds| / dt * smooth_sign(proj), as TEB's velocity and
// acceleration edges weigh it.
template <typename T>
void segment_velocity(const T* a, const T* b, const T* dt, T* v, T* omega, bool smooth = false) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T dx = b[0] - a[0], dy = b[1] - a[1];
  const T dist = sqrt(dx * dx + dy * dy + T(1e-12));
  const T proj = dx * cos(a[2]) + dy * sin(a[2]);
  if (smooth)
    *v = dist / dt[0] * smooth_sign(proj);
  else
    *v = (proj >= T(0) ? dist : -dist) / dt[0];
  *omega = wrap(b[2] - a[2]) / dt[0];
}

// Time optimality, Eq. 19's gamma_T dT^2: sqrt(w) * dT.
struct TimeTerm {
  double sw;
  template <typename T>
  bool operator()(const T* dt, T* r) const {
    r[0] = T(sw) * dt[0];
    return true;
  }
};

// Non-holonomic kinematics, Eq. 18's kappa(s_i, s_i+1) = 0 as Eq. 19's f_kappa (the
// segment bisects both headings), and forward drive.
struct KinematicsTerm {
  double sw_nh, sw_fwd;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    using std::cos;
    using std::sin;
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    r[0] = T(sw_nh) * ((cos(a[2]) + cos(b[2])) * dy - (sin(a[2]) + sin(b[2])) * dx);
    r[1] = T(sw_fwd) * hinge_below(dx * cos(a[2]) + dy * sin(a[2]), 0.0, 0.0);
    return true;
  }
};

// Linear and angular velocity bounds of one segment (Eq. 17's nu_i, Eq. 18's bounds,
// part of Eq. 19's f_u).
struct VelocityTerm {
  double sw_v, sw_w, v_max, v_back, w_max, eps;
  bool smooth_sign = false;  // segment_velocity's sign
  template <typename T>
  bool operator()(const T* a, const T* b, const T* dt, T* r) const {
    T v, w;
    segment_velocity(a, b, dt, &v, &w, smooth_sign);
    residuals(v, w, r);
    return true;
  }
  template <typename T>
  void residuals(const T& v, const T& w, T* r) const {
    r[0] = T(sw_v) * (v >= T(0) ? hinge_abs(v, v_max, eps) : hinge_abs(v, v_back, eps));
    r[1] = T(sw_w) * hinge_abs(w, w_max, eps);
  }
};

// Accelerations between two consecutive segments a -> b -> c (Eq. 17's a_i, Eq. 18's
// bounds, part of Eq. 19's f_u).
struct AccelerationTerm {
  double sw_a, sw_al, a_max, al_max, eps;
  bool smooth_sign = false;  // segment_velocity's sign
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, const T* dt1, const T* dt2, T* r) const {
    T v1, w1, v2, w2;
    segment_velocity(a, b, dt1, &v1, &w1, smooth_sign);
    segment_velocity(b, c, dt2, &v2, &w2, smooth_sign);
    residuals(v1, w1, v2, w2, dt1[0] + dt2[0], r);
    return true;
  }
  template <typename T>
  void residuals(const T& v1, const T& w1, const T& v2, const T& w2, const T& tsum, T* r) const {
    r[0] = T(sw_a) * hinge_abs(T(2) * (v2 - v1) / tsum, a_max, eps);
    r[1] = T(sw_al) * hinge_abs(T(2) * (w2 - w1) / tsum, al_max, eps);
  }
};

// Acceleration from a known velocity (the robot's, at the start: from_fixed = true) or
// to one (zero at the goal: from_fixed = false) over one segment.
struct BoundaryAccelerationTerm {
  double sw_a, sw_al, a_max, al_max, eps;
  double v_fixed, w_fixed;
  bool from_fixed;
  bool smooth_sign = false;  // segment_velocity's sign
  template <typename T>
  bool operator()(const T* a, const T* b, const T* dt, T* r) const {
    T v, w;
    segment_velocity(a, b, dt, &v, &w, smooth_sign);
    residuals(v, w, dt[0], r);
    return true;
  }
  template <typename T>
  void residuals(const T& v, const T& w, const T& dt, T* r) const {
    const T dv = from_fixed ? v - T(v_fixed) : T(v_fixed) - v;
    const T dw = from_fixed ? w - T(w_fixed) : T(w_fixed) - w;
    r[0] = T(sw_a) * hinge_abs(dv / dt, a_max, eps);
    r[1] = T(sw_al) * hinge_abs(dw / dt, al_max, eps);
  }
};

// Clearance from one obstacle point (held fixed during LM): not in the paper's Eq. 19;
// TEB's obstacle term, for the forest's trees.
struct ObstacleTerm {
  double sw, ox, oy, min_dist, eps;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::sqrt;
    const T dx = p[0] - T(ox), dy = p[1] - T(oy);
    r[0] = T(sw) * hinge_below(sqrt(dx * dx + dy * dy + T(1e-12)), min_dist, eps);
    return true;
  }
};

// ObstacleTerm with TEB's inflation residual (EdgeInflatedObstacle): a second, weakly
// weighted penalty max(0, inflation_dist - d) with no margin, a buffer zone beyond
// min_dist. The obstacle weight grows each outer round, the inflation weight does not.
struct InflatedObstacleTerm {
  double sw, ox, oy, min_dist, eps;
  double sw_inflation, inflation_dist;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::sqrt;
    const T dx = p[0] - T(ox), dy = p[1] - T(oy);
    const T d = sqrt(dx * dx + dy * dy + T(1e-12));
    r[0] = T(sw) * hinge_below(d, min_dist, eps);
    r[1] = T(sw_inflation) * hinge_below(d, inflation_dist, 0.0);
    return true;
  }
};

// Attraction to a via point of the global path (TEB's; not in the paper's Eq. 19).
struct ViaPointTerm {
  double sw, vx, vy;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(sw) * (p[0] - T(vx));
    r[1] = T(sw) * (p[1] - T(vy));
    return true;
  }
};

// ---- The same terms with hand-written Jacobians, for the solver's hot path. Each
// cost function evaluates its residuals with the functor's arithmetic at T = double
// (through the functor, or its residuals() step on the velocities computed once with
// their derivatives, and the trigonometry shared; AutoDiff's Jet evaluation differs
// only by rounding) and its Jacobian in closed form, taking every hinge's branch on the same
// comparisons as the functor (as automatic differentiation does).
// tests/planners/test_teb_terms.cpp checks each one against the automatic derivative
// and against central differences.
namespace analytic {

// d/dx of max(0, |x| - (bound - eps)): sign(x) where active (x < 0 -> -1), else 0.
inline double hinge_abs_slope(double x, double bound, double eps) {
  const double ax = x < 0.0 ? -x : x;
  return ax - (bound - eps) > 0.0 ? (x < 0.0 ? -1.0 : 1.0) : 0.0;
}

// segment_velocity's v and omega with their partial derivatives.
struct SegmentVelocity {
  double v = 0, w = 0;
  double dv_a[2] = {0, 0}, dv_b[2] = {0, 0}, dv_dt = 0;  // dv/d(a.x, a.y), dv/d(b.x, b.y), dv/d dt
  double dv_ayaw = 0;                                    // dv/d a.yaw: 0 with the hard sign
  double dw_ayaw = 0, dw_byaw = 0, dw_dt = 0;            // domega/d a.yaw, d b.yaw, d dt
  bool smooth = false;                                   // the sign: smooth_sign (true) or hard
  SegmentVelocity() = default;
  SegmentVelocity(const double* a, const double* b, const double* dt, bool smooth_sign = false)
      : SegmentVelocity(a, b, dt, smooth_sign, std::cos(a[2]), std::sin(a[2])) {}
  // With cos and sin of a's heading given (HeadingTrig's: the same values).
  SegmentVelocity(const double* a, const double* b, const double* dt, bool smooth_sign, double ca, double sa)
      : smooth(smooth_sign) {
    // segment_velocity's arithmetic, once, with the derivatives.
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double dist = std::sqrt(dx * dx + dy * dy + 1e-12);
    const double proj = dx * ca + dy * sa;
    w = wrap(b[2] - a[2]) / dt[0];  // atan2(sin, cos), as the functor: plans stay bit-identical
    if (!smooth) {
      v = (proj >= 0.0 ? dist : -dist) / dt[0];
      const double k = (proj >= 0.0 ? 1.0 : -1.0) / (dist * dt[0]);
      dv_b[0] = k * dx, dv_b[1] = k * dy;
    } else {
      // v = (dist / dt) s(proj), s = smooth_sign, s'(proj) = 100 / (1 + |100 proj|)^2.
      const double speed = dist / dt[0], x = 100.0 * proj, ax = x < 0.0 ? -x : x;
      const double s = x / (1.0 + ax), ds = 100.0 / ((1.0 + ax) * (1.0 + ax));
      v = speed * s;
      const double k = s / (dist * dt[0]), kp = speed * ds;
      dv_b[0] = k * dx + kp * ca, dv_b[1] = k * dy + kp * sa;
      dv_ayaw = kp * (dy * ca - dx * sa);
    }
    dv_a[0] = -dv_b[0], dv_a[1] = -dv_b[1];
    dv_dt = -v / dt[0];
    dw_byaw = 1.0 / dt[0];
    dw_ayaw = -dw_byaw;
    dw_dt = -w / dt[0];
  }
};

// cos and sin of each pose's heading at the point being evaluated, shared by the
// kinematics term (both ends of a segment) and the segment velocities (its start): an
// entry is recomputed when its heading changes (compared bit for bit), so the values are
// those of std::cos and std::sin in every term. Not thread-safe (as SegmentVelocities).
class HeadingTrig {
 public:
  struct CosSin {
    double c = 1.0, s = 0.0;
  };
  void resize(std::size_t poses) { e_.assign(poses, Entry{}); }
  CosSin at(std::size_t k, double yaw) const {
    Entry& e = e_[k];
    if (!(e.valid && e.yaw == yaw)) e = Entry{true, yaw, {std::cos(yaw), std::sin(yaw)}};
    return e.cs;
  }

 private:
  struct Entry {
    bool valid = false;
    double yaw = 0.0;
    CosSin cs;
  };
  mutable std::vector<Entry> e_;
};

// The band's segment velocities at the point being evaluated, shared by the terms that
// need them: segment k's v and omega serve its velocity term, the acceleration terms
// of k - 1 and k and a boundary term, and LM evaluates each accepted point more than
// once. An entry is recomputed when its segment's parameters change (compared bit for
// bit), so the values are exactly those of computing them in every term. Not
// thread-safe: the solvers evaluate serially (Ceres with num_threads = 1).
class SegmentVelocities {
 public:
  // Segments 0 .. segments - 1, between poses 0 .. segments.
  void resize(std::size_t segments) {
    e_.assign(segments, Entry{});
    trig_.resize(segments + 1);
  }
  // Segment k, a -> b over dt (pointers into the band's parameters; a is pose k).
  const SegmentVelocity& at(std::size_t k, const double* a, const double* b, const double* dt,
                            bool smooth = false) const {
    Entry& e = e_[k];
    const double key[7] = {a[0], a[1], a[2], b[0], b[1], b[2], dt[0]};
    bool same = e.valid && e.s.smooth == smooth;
    for (int i = 0; i < 7 && same; ++i) same = key[i] == e.key[i];
    if (!same) {
      const HeadingTrig::CosSin t = trig_.at(k, a[2]);
      e.s = SegmentVelocity(a, b, dt, smooth, t.c, t.s);
      for (int i = 0; i < 7; ++i) e.key[i] = key[i];
      e.valid = true;
    }
    return e.s;
  }
  // Pose k's heading's cos and sin.
  const HeadingTrig& trig() const { return trig_; }

 private:
  struct Entry {
    bool valid = false;
    double key[7] = {0, 0, 0, 0, 0, 0, 0};
    SegmentVelocity s;
  };
  mutable std::vector<Entry> e_;
  HeadingTrig trig_;
};

// Where a term finds its segments' velocities: in `cache` (segment `k` and, for the
// acceleration term, k + 1) or, with no cache, computed in place.
struct SegmentSource {
  const SegmentVelocities* cache = nullptr;
  std::size_t k = 0;
  SegmentVelocity get(std::size_t offset, const double* a, const double* b, const double* dt,
                      bool smooth = false) const {
    return cache ? cache->at(k + offset, a, b, dt, smooth) : SegmentVelocity(a, b, dt, smooth);
  }
};

class TimeCost final : public ceres::SizedCostFunction<1, 1> {
 public:
  explicit TimeCost(const TimeTerm& f) : f_(f) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    f_(p[0], r);
    if (J && J[0]) J[0][0] = f_.sw;
    return true;
  }

 private:
  TimeTerm f_;
};

class KinematicsCost final : public ceres::SizedCostFunction<2, 3, 3> {
 public:
  // src.k: the segment a -> b, whose poses' cos and sin src's cache shares.
  explicit KinematicsCost(const KinematicsTerm& f, SegmentSource src = {}) : f_(f), src_(src) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double *a = p[0], *b = p[1];
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    double ca, sa, cb, sb;
    if (src_.cache) {
      const HeadingTrig::CosSin ta = src_.cache->trig().at(src_.k, a[2]), tb = src_.cache->trig().at(src_.k + 1, b[2]);
      ca = ta.c, sa = ta.s, cb = tb.c, sb = tb.s;
    } else {
      ca = std::cos(a[2]), sa = std::sin(a[2]), cb = std::cos(b[2]), sb = std::sin(b[2]);
    }
    // KinematicsTerm's arithmetic on the same values.
    r[0] = f_.sw_nh * ((ca + cb) * dy - (sa + sb) * dx);
    r[1] = f_.sw_fwd * hinge_below(dx * ca + dy * sa, 0.0, 0.0);
    if (!J) return true;
    const double nh = f_.sw_nh;
    // Forward drive: active where the hinge max(0, -proj) is.
    const bool back = 0.0 - (dx * ca + dy * sa) > 0.0;
    const double fw = back ? f_.sw_fwd : 0.0;
    if (J[0]) {
      double* j = J[0];
      j[0] = nh * (sa + sb), j[1] = -nh * (ca + cb), j[2] = -nh * (sa * dy + ca * dx);
      j[3] = fw * ca, j[4] = fw * sa, j[5] = fw * (dx * sa - dy * ca);
    }
    if (J[1]) {
      double* j = J[1];
      j[0] = -nh * (sa + sb), j[1] = nh * (ca + cb), j[2] = -nh * (sb * dy + cb * dx);
      j[3] = -fw * ca, j[4] = -fw * sa, j[5] = 0.0;
    }
    return true;
  }

 private:
  KinematicsTerm f_;
  SegmentSource src_;
};

class VelocityCost final : public ceres::SizedCostFunction<2, 3, 3, 1> {
 public:
  explicit VelocityCost(const VelocityTerm& f, SegmentSource src = {}) : f_(f), src_(src) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const SegmentVelocity s = src_.get(0, p[0], p[1], p[2], f_.smooth_sign);
    f_.residuals(s.v, s.w, r);
    if (!J) return true;
    const double gv = f_.sw_v * hinge_abs_slope(s.v, s.v >= 0.0 ? f_.v_max : f_.v_back, f_.eps);
    const double gw = f_.sw_w * hinge_abs_slope(s.w, f_.w_max, f_.eps);
    if (J[0]) {
      double* j = J[0];
      j[0] = gv * s.dv_a[0], j[1] = gv * s.dv_a[1], j[2] = s.smooth ? gv * s.dv_ayaw : 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = gw * s.dw_ayaw;
    }
    if (J[1]) {
      double* j = J[1];
      j[0] = gv * s.dv_b[0], j[1] = gv * s.dv_b[1], j[2] = 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = gw * s.dw_byaw;
    }
    if (J[2]) J[2][0] = gv * s.dv_dt, J[2][1] = gw * s.dw_dt;
    return true;
  }

 private:
  VelocityTerm f_;
  SegmentSource src_;
};

class AccelerationCost final : public ceres::SizedCostFunction<2, 3, 3, 3, 1, 1> {
 public:
  // src.k: the segment a -> b (the second is k + 1).
  explicit AccelerationCost(const AccelerationTerm& f, SegmentSource src = {}) : f_(f), src_(src) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const SegmentVelocity s1 = src_.get(0, p[0], p[1], p[3], f_.smooth_sign),
                          s2 = src_.get(1, p[1], p[2], p[4], f_.smooth_sign);
    const double tsum = p[3][0] + p[4][0];
    f_.residuals(s1.v, s1.w, s2.v, s2.w, tsum, r);
    if (!J) return true;
    const double qa = 2.0 * (s2.v - s1.v) / tsum, qw = 2.0 * (s2.w - s1.w) / tsum;
    // r = sw * hinge(q), q = 2 (x2 - x1) / tsum: dr = g (2 / tsum) (dx2 - dx1) - g q / tsum dtsum.
    const double ga = f_.sw_a * hinge_abs_slope(qa, f_.a_max, f_.eps);
    const double gw = f_.sw_al * hinge_abs_slope(qw, f_.al_max, f_.eps);
    const double ka = 2.0 * ga / tsum, kw = 2.0 * gw / tsum;
    if (J[0]) {
      double* j = J[0];
      j[0] = -ka * s1.dv_a[0], j[1] = -ka * s1.dv_a[1], j[2] = s1.smooth ? -ka * s1.dv_ayaw : 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = -kw * s1.dw_ayaw;
    }
    if (J[1]) {
      double* j = J[1];
      j[0] = ka * (s2.dv_a[0] - s1.dv_b[0]), j[1] = ka * (s2.dv_a[1] - s1.dv_b[1]);
      j[2] = s2.smooth ? ka * s2.dv_ayaw : 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = kw * (s2.dw_ayaw - s1.dw_byaw);
    }
    if (J[2]) {
      double* j = J[2];
      j[0] = ka * s2.dv_b[0], j[1] = ka * s2.dv_b[1], j[2] = 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = kw * s2.dw_byaw;
    }
    if (J[3]) J[3][0] = -ka * s1.dv_dt - ga * qa / tsum, J[3][1] = -kw * s1.dw_dt - gw * qw / tsum;
    if (J[4]) J[4][0] = ka * s2.dv_dt - ga * qa / tsum, J[4][1] = kw * s2.dw_dt - gw * qw / tsum;
    return true;
  }

 private:
  AccelerationTerm f_;
  SegmentSource src_;
};

class BoundaryAccelerationCost final : public ceres::SizedCostFunction<2, 3, 3, 1> {
 public:
  explicit BoundaryAccelerationCost(const BoundaryAccelerationTerm& f, SegmentSource src = {}) : f_(f), src_(src) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const SegmentVelocity s = src_.get(0, p[0], p[1], p[2], f_.smooth_sign);
    f_.residuals(s.v, s.w, p[2][0], r);
    if (!J) return true;
    const double dt = p[2][0], sg = f_.from_fixed ? 1.0 : -1.0;
    const double dv = f_.from_fixed ? s.v - f_.v_fixed : f_.v_fixed - s.v;
    const double dw = f_.from_fixed ? s.w - f_.w_fixed : f_.w_fixed - s.w;
    // r = sw * hinge(q), q = d / dt with d = sg (x - x_fixed).
    const double qa = dv / dt, qw = dw / dt;
    const double ga = f_.sw_a * hinge_abs_slope(qa, f_.a_max, f_.eps);
    const double gw = f_.sw_al * hinge_abs_slope(qw, f_.al_max, f_.eps);
    const double ka = sg * ga / dt, kw = sg * gw / dt;
    if (J[0]) {
      double* j = J[0];
      j[0] = ka * s.dv_a[0], j[1] = ka * s.dv_a[1], j[2] = s.smooth ? ka * s.dv_ayaw : 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = kw * s.dw_ayaw;
    }
    if (J[1]) {
      double* j = J[1];
      j[0] = ka * s.dv_b[0], j[1] = ka * s.dv_b[1], j[2] = 0.0;
      j[3] = 0.0, j[4] = 0.0, j[5] = kw * s.dw_byaw;
    }
    if (J[2]) J[2][0] = ka * s.dv_dt - ga * qa / dt, J[2][1] = kw * s.dw_dt - gw * qw / dt;
    return true;
  }

 private:
  BoundaryAccelerationTerm f_;
  SegmentSource src_;
};

class ObstacleCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  explicit ObstacleCost(const ObstacleTerm& f) : f_(f) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    f_(p[0], r);
    if (!J || !J[0]) return true;
    const double dx = p[0][0] - f_.ox, dy = p[0][1] - f_.oy;
    const double dist = std::sqrt(dx * dx + dy * dy + 1e-12);
    const double g = (f_.min_dist + f_.eps) - dist > 0.0 ? -f_.sw / dist : 0.0;
    J[0][0] = g * dx, J[0][1] = g * dy, J[0][2] = 0.0;
    return true;
  }

 private:
  ObstacleTerm f_;
};

class InflatedObstacleCost final : public ceres::SizedCostFunction<2, 3> {
 public:
  explicit InflatedObstacleCost(const InflatedObstacleTerm& f) : f_(f) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    f_(p[0], r);
    if (!J || !J[0]) return true;
    const double dx = p[0][0] - f_.ox, dy = p[0][1] - f_.oy;
    const double dist = std::sqrt(dx * dx + dy * dy + 1e-12);
    const double g0 = (f_.min_dist + f_.eps) - dist > 0.0 ? -f_.sw / dist : 0.0;
    const double g1 = f_.inflation_dist - dist > 0.0 ? -f_.sw_inflation / dist : 0.0;
    double* j = J[0];
    j[0] = g0 * dx, j[1] = g0 * dy, j[2] = 0.0;
    j[3] = g1 * dx, j[4] = g1 * dy, j[5] = 0.0;
    return true;
  }

 private:
  InflatedObstacleTerm f_;
};

class ViaPointCost final : public ceres::SizedCostFunction<2, 3> {
 public:
  explicit ViaPointCost(const ViaPointTerm& f) : f_(f) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    f_(p[0], r);
    if (J && J[0]) {
      double* j = J[0];
      j[0] = f_.sw, j[1] = 0.0, j[2] = 0.0;
      j[3] = 0.0, j[4] = f_.sw, j[5] = 0.0;
    }
    return true;
  }

 private:
  ViaPointTerm f_;
};

}  // namespace analytic

}  // namespace capbench::teb_terms
