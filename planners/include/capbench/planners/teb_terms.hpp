#pragma once
// The cost functors of the timed elastic band, templated for Ceres' automatic
// differentiation. Every residual is sqrt(weight) * penalty, so Ceres' cost
// 1/2 sum r^2 is the weighted squared penalty of TEB. Hinges are linear with margin
// epsilon: a bound b is penalised from b - epsilon on (TEB's penaltyBoundToInterval).
// Header-only so the TEB baseline can reuse the terms; it needs Ceres on the include
// path (link Ceres::ceres).
#include <ceres/ceres.h>

#include <cmath>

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

// Signed forward speed and yaw rate of the segment a -> b over dt: |ds| / dt with the
// sign of the motion along a's heading (TEB's convention).
template <typename T>
void segment_velocity(const T* a, const T* b, const T* dt, T* v, T* omega) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T dx = b[0] - a[0], dy = b[1] - a[1];
  const T dist = sqrt(dx * dx + dy * dy + T(1e-12));
  const T proj = dx * cos(a[2]) + dy * sin(a[2]);
  *v = (proj >= T(0) ? dist : -dist) / dt[0];
  *omega = wrap(b[2] - a[2]) / dt[0];
}

// Time optimality: sqrt(w) * dT.
struct TimeTerm {
  double sw;
  template <typename T>
  bool operator()(const T* dt, T* r) const {
    r[0] = T(sw) * dt[0];
    return true;
  }
};

// Non-holonomic kinematics (the segment bisects both headings) and forward drive.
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

// Linear and angular velocity bounds of one segment.
struct VelocityTerm {
  double sw_v, sw_w, v_max, v_back, w_max, eps;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* dt, T* r) const {
    T v, w;
    segment_velocity(a, b, dt, &v, &w);
    r[0] = T(sw_v) * (v >= T(0) ? hinge_abs(v, v_max, eps) : hinge_abs(v, v_back, eps));
    r[1] = T(sw_w) * hinge_abs(w, w_max, eps);
    return true;
  }
};

// Accelerations between two consecutive segments a -> b -> c.
struct AccelerationTerm {
  double sw_a, sw_al, a_max, al_max, eps;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* c, const T* dt1, const T* dt2, T* r) const {
    T v1, w1, v2, w2;
    segment_velocity(a, b, dt1, &v1, &w1);
    segment_velocity(b, c, dt2, &v2, &w2);
    const T tsum = dt1[0] + dt2[0];
    r[0] = T(sw_a) * hinge_abs(T(2) * (v2 - v1) / tsum, a_max, eps);
    r[1] = T(sw_al) * hinge_abs(T(2) * (w2 - w1) / tsum, al_max, eps);
    return true;
  }
};

// Acceleration from a known velocity (the robot's, at the start: from_fixed = true) or
// to one (zero at the goal: from_fixed = false) over one segment.
struct BoundaryAccelerationTerm {
  double sw_a, sw_al, a_max, al_max, eps;
  double v_fixed, w_fixed;
  bool from_fixed;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* dt, T* r) const {
    T v, w;
    segment_velocity(a, b, dt, &v, &w);
    const T dv = from_fixed ? v - T(v_fixed) : T(v_fixed) - v;
    const T dw = from_fixed ? w - T(w_fixed) : T(w_fixed) - w;
    r[0] = T(sw_a) * hinge_abs(dv / dt[0], a_max, eps);
    r[1] = T(sw_al) * hinge_abs(dw / dt[0], al_max, eps);
    return true;
  }
};

// Clearance from one obstacle point (held fixed during LM).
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

// Attraction to a via point.
struct ViaPointTerm {
  double sw, vx, vy;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(sw) * (p[0] - T(vx));
    r[1] = T(sw) * (p[1] - T(vy));
    return true;
  }
};

// CAP's capsizing-safety term f_theta = |wrap(theta - theta_c)|^2 (theta_c held
// fixed during LM). Where no heading is traversable a second, constant residual
// sqrt(w * none_penalty) keeps the cost large but finite.
struct CapsizeTerm {
  double sw, theta_c, s_none;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(sw) * wrap(p[2] - T(theta_c));
    r[1] = T(s_none);
    return true;
  }
};

}  // namespace capbench::teb_terms
