#pragma once
// CAP's terms, all in this file: what CAP adds to the timed elastic band's terms
// (teb_terms.hpp, Eq. 17-19 of the paper):
//   - f_Theta of Eq. 20, the capsizing-safety term on each pose's heading
//     (CapsizeTerm, CapsizeCost), weighted by cap.w_capsize (gamma_Theta of Eq. 19);
//   - the tilt excess (TiltExcessCost; not in the paper): the tilt beyond the limit where
//     no heading is traversable, cap.w_tilt_excess;
//   - the segment rise (SegmentRiseCost; not in the paper): a segment's pitch beyond
//     that limit, cap.w_segment_rise;
//   - f_Theta and the tilt excess at segment midpoints (SegmentCapsizeTerm,
//     SegmentTiltExcessCost; not in the paper), cap.segment_terms.
// CapsizeHook (cap_planner.cpp) adds them to the band each outer iteration. Includes
// Ceres: for the planner's sources and its tests.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "capbench/planners/cap_planner.hpp"
#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/planners/teb_terms.hpp"

namespace capbench {

// The ground normal that f_Theta's classification and the tilt-excess term read at a
// pose [x, y, yaw] (cap.normal). Built from the field alone: the Kriged normal at
// (x, y), whatever the heading (cap.normal = kriged). Built with a robot model: Eq. 9's
// normal, the SVD plane through the model's four contacts (l along the heading, w
// across) at heading yaw, each contact's height the field's Kriged height
// (map_se2_to_se3 in se2_to_se3.hpp; cap.normal = contact_plane). On a plane the two
// agree (the field reproduces planes); where the ground bends within the contact
// rectangle they differ, and the contact plane depends on the heading.
class PoseNormal {
 public:
  explicit PoseNormal(const GroundNormalField& field) : field_(&field) {}
  PoseNormal(const GroundNormalField& field, const RobotModel& contacts) : field_(&field), contacts_(contacts) {}
  // Unit, z > 0.
  Eigen::Vector3d operator()(double x, double y, double yaw) const;
  bool heading_dependent() const { return contacts_.has_value(); }
  const GroundNormalField& field() const { return *field_; }
  // The contact model (heading_dependent() only).
  const RobotModel& contacts() const { return *contacts_; }

 private:
  const GroundNormalField* field_;
  std::optional<RobotModel> contacts_;
};

// f_Theta, Eq. 20 (\label{eq: cap_constraint}; weighted by gamma_Theta = cap.w_capsize in Eq. 19): the capsizing-
// safety term |wrap(theta - theta_c)|^2 toward the centre theta_c of the nearest
// traversable heading interval of H (traversable_orientation.hpp; theta_c held fixed
// during LM). Where no heading
// is traversable the paper writes infinity; here a second, constant residual
// sqrt(w * none_penalty) keeps the cost large but finite.
struct CapsizeTerm {
  double sw, theta_c, s_none;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(sw) * teb_terms::wrap(p[2] - T(theta_c));
    r[1] = T(s_none);
    return true;
  }
};

// f_Theta with its Jacobian in closed form, for the solver's hot path.
class CapsizeCost final : public ceres::SizedCostFunction<2, 3> {
 public:
  explicit CapsizeCost(const CapsizeTerm& f) : f_(f) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    f_(p[0], r);
    if (J && J[0]) {
      // d wrap(x) / dx = 1 (atan2(sin x, cos x) has unit slope everywhere).
      double* j = J[0];
      j[0] = 0.0, j[1] = 0.0, j[2] = f_.sw;
      j[3] = 0.0, j[4] = 0.0, j[5] = 0.0;
    }
    return true;
  }

 private:
  CapsizeTerm f_;
};

// The tilt-excess residual s * max(0, xi(x, y, yaw) - xi_none) of one pose [x, y, yaw],
// xi the tilt of the PoseNormal (the Kriged normal: no heading dependence; the contact
// plane: a function of the heading too), with its Jacobian as TiltGradient
// (cap_planner.hpp) says.
class TiltExcessCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  TiltExcessCost(const GroundNormalField& field, double xi_none, double s,
                 TiltGradient gradient = TiltGradient::kDifference)
      : TiltExcessCost(PoseNormal(field), xi_none, s, gradient) {}
  TiltExcessCost(const PoseNormal& normal, double xi_none, double s,
                 TiltGradient gradient = TiltGradient::kDifference);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  double tilt(double x, double y, double yaw) const;

 private:
  // Evaluate()'s analytic branch (memo already missed): fills the memo, r and jac.
  bool evaluate_analytic(double x, double y, bool want_j, double* r, double** jac) const;
  PoseNormal normal_;
  // [m] the position step; [rad] the heading step, which moves the contacts' corners by
  // about the position step (contact plane only).
  double xi_none_, s_, step_, yaw_step_;
  bool analytic_;  // TiltGradient::kAnalytic on the Kriged normal
  // The last evaluation (not thread-safe: one cost function per residual block, and
  // the planner's solver is single-threaded).
  mutable bool memo_valid_ = false, memo_has_j_ = false;
  mutable double memo_x_ = 0, memo_y_ = 0, memo_yaw_ = 0, memo_r_ = 0, memo_j_[3] = {0, 0, 0};
};

// Segment terms. The band's poses lie 0.2-0.5 m apart, and terms evaluated only at
// the poses let LM slide the poses off a steep patch while the segment between two
// of them runs straight across it (seen on hilliness: a 1.6 m segment over a 38 deg
// rise, which the robot then drove and tipped on). These evaluate the same terms at
// the midpoint of each segment a -> b, heading the mean of the two headings.

// Tilt excess at the midpoint of a -> b, heading the mean of the two (which matters for
// the contact plane only); each pose gets half of the midpoint's gradient.
class SegmentTiltExcessCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  SegmentTiltExcessCost(const GroundNormalField& field, double xi_none, double s,
                        TiltGradient gradient = TiltGradient::kDifference)
      : point_(field, xi_none, s, gradient) {}
  SegmentTiltExcessCost(const PoseNormal& normal, double xi_none, double s,
                        TiltGradient gradient = TiltGradient::kDifference)
      : point_(normal, xi_none, s, gradient) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  TiltExcessCost point_;
};

// Kriged height and slope of the band's poses, each computed once per position: a
// pose serves its two segments' rise terms, and LM evaluates each accepted point more
// than once. Not thread-safe (as TiltExcessCost's memo: the solvers evaluate serially).
class PoseHeights {
 public:
  struct Point {
    bool valid = false;
    double x = 0, y = 0;
    double z = 0, dzdx = 0, dzdy = 0;  // the slope from the Kriged normal: -n.xy / n.z
  };
  explicit PoseHeights(const GroundNormalField& field) : field_(field) {}
  void resize(std::size_t poses) { p_.assign(poses, Point{}); }
  const Point& at(std::size_t k, double x, double y) const;

 private:
  const GroundNormalField& field_;
  mutable std::vector<Point> p_;
};

// Segment rise of segment k -> k+1: s * max(0, beta - xi_none) with
// beta = atan(|z(b) - z(a)| / |b - a|), the pitch of the robot driving the straight
// segment. No traversable pose pitches more than xi_none (the tilt above which no
// heading is traversable), so a segment that rises faster crosses ground that the pose
// terms never see: LM's way past a steep face, leaving poses on both sides of it
// ("tunnelling", seen on hilliness's west face: 1.6 m segments rising 1.4 m). The
// Jacobian takes the height's gradient from the Kriged normal at each end (the same
// field query as the height), not from differentiating the Kriged height itself: the
// two agree to the field's smoothing (see the test).
class SegmentRiseCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  SegmentRiseCost(const PoseHeights& heights, std::size_t k, double xi_none, double s)
      : h_(heights), k_(k), xi_none_(xi_none), s_(s) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  const PoseHeights& h_;
  std::size_t k_;
  double xi_none_, s_;
};

// f_Theta (Eq. 20) at the midpoint: sqrt(w) * wrap(mean heading - theta_c), theta_c of the
// midpoint held fixed during LM, plus the constant none residual (CapsizeTerm's form).
struct SegmentCapsizeTerm {
  double sw, theta_c, s_none;
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    const T mid = a[2] + T(0.5) * teb_terms::wrap(b[2] - a[2]);
    r[0] = T(sw) * teb_terms::wrap(mid - T(theta_c));
    r[1] = T(s_none);
    return true;
  }
};

}  // namespace capbench
