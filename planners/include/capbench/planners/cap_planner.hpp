#pragma once
// The Capsizing-Aware Planner (Section II, Alg. 1 of the paper): a timed elastic band
// on the ground normal field of the local map, with the capsizing-safety term
//     f_theta(s_i) = | wrap(theta_i - theta_c(x_i, y_i)) |^2
// toward the centre theta_c of the nearest traversable heading interval. theta_c
// depends on the pose through the ground normal (cap.normal: the field's at the pose
// position, or the contact plane's at its position and heading); it is held constant
// while LM runs and recomputed every outer iteration (as TEB does for obstacles), so
// the term acts on the heading only. Zero where every heading is traversable; where none is,
// the residual adds a finite constant (none_penalty) to the pull toward the least bad
// heading, never infinity or NaN.
#include <string>
#include <utility>
#include <vector>

#include "capbench/planners/ground_normal_field.hpp"
#include "capbench/planners/homotopy.hpp"
#include "capbench/planners/local_goal.hpp"
#include "capbench/planners/robot_model.hpp"
#include "capbench/planners/teb_core.hpp"
#include "capbench/planners/types.hpp"

namespace capbench {

class YamlReader;

// CAP's TEB settings: TebConfig's defaults, solved by BandLm (cap.solver = band_lm; see
// band_lm.hpp, and results/NOTES.md for the measurements behind the choice).
TebConfig cap_teb_defaults();

// The ground normal that f_theta (Eq. 8, 20) and the tilt-excess term read at a pose
// (cap.normal): kKriged, the ground normal field's normal at the pose centre
// (ground_normal_field.hpp); kContactPlane, the normal of the SVD plane through the
// four wheel contacts at the pose's heading, their heights from the same field (Eq. 9,
// se2_to_se3.hpp; PoseNormal in cap_terms.hpp).
enum class CapNormal { kKriged, kContactPlane };
const std::vector<std::pair<CapNormal, std::string>>& cap_normal_names();

// How the tilt-excess term differentiates the tilt (cap.tilt_gradient; TiltExcessCost
// in cap_terms.hpp). kDifference: central differences half a cell wide, five field
// queries. kAnalytic: the Kriged normal's exact derivative within its 3x3 support
// (GroundNormalField::normal_gradient), one query. The contact plane (cap.normal =
// contact_plane) has no closed form here and is differenced under either.
enum class TiltGradient { kDifference, kAnalytic };
const std::vector<std::pair<TiltGradient, std::string>>& tilt_gradient_names();

struct CapConfig {
  // "capbench" (the defaults below) or "paper": the paper's form of CAP (preset()).
  std::string preset_name = "capbench";
  TebConfig teb = cap_teb_defaults();  // keys without prefix: cap.dt_ref, cap.v_max, ...
  GroundNormalFieldConfig gnf;   // cap.variogram_range_cells
  // gamma_Theta of Eq. 19 [1/rad^2]. Chosen on the 37 deg plane test (results/NOTES.md).
  double w_capsize = 1.0;
  double none_penalty = 10.0;    // [rad^2] added where no heading is traversable
  // [rad] stability reserve in the traversable-orientation test (see
  // traversable_orientation.hpp); 0 is the paper's static Eq. 8. In [0, 0.5]. The
  // default (8.6 deg) is the choice of the tuning experiment, which leaves Table I's
  // task out (experiments/tuning/cap-tip-margin.yaml, results/tuning/).
  double tip_margin = 0.15;
  // [1/rad^2] where no heading is traversable, f_theta gives the band no reason to
  // move: this term (an addition to the paper, scaled by w_capsize like f_theta)
  // penalises the tilt beyond the none-traversable limit, (xi - xi_none)^2, so that
  // poses slide off the faces. 0 switches it off.
  double w_tilt_excess = 100.0;
  // [1/rad^2] the segment rise term (an addition to the paper, scaled by w_capsize like
  // f_theta): (beta - xi_none)^2 where a segment's pitch beta exceeds what any
  // traversable pose can have (SegmentRiseCost in cap_terms.hpp); given, each outer
  // iteration, to the segments that rise within tip_margin of that limit. 0 switches it
  // off. The default is w_tilt_excess's: the same excess, measured along the segment.
  double w_segment_rise = 100.0;
  // [rad] the rise term is given to the segments that rise within this of the limit
  // (it is zero below the limit: this only saves its evaluations where LM cannot reach
  // the limit within one outer iteration).
  double rise_watch = 0.35;
  // true: f_theta and the tilt-excess term also at the midpoint of every segment (see
  // cap_terms.hpp: without them a segment can cross a steep patch between two poses);
  // false (default): at the poses only, as the paper writes Eq. 19. Off by default: no
  // measured gain, twice the solve time (results/NOTES.md).
  bool segment_terms = false;
  // Which normal classifies a pose's headings (CapNormal above). kKriged (capbench's
  // default) reads the field at the pose centre, whatever the heading; kContactPlane
  // (the paper preset) is Eq. 9's plane of the contacts: it depends on the heading, so
  // each outer iteration takes it at the pose's current heading and holds it, with
  // theta_c, while LM runs. The tilt-excess term and the segment midpoints read the same
  // normal; the segment-rise term reads heights only and is the same for both.
  CapNormal normal = CapNormal::kKriged;
  // The tilt-excess term's Jacobian (TiltGradient above).
  TiltGradient tilt_gradient = TiltGradient::kDifference;
  // The local goal (local_goal.hpp): TEB's, on the global path where there is one.
  LocalGoalConfig goal;
  // Homotopy-class planning (homotopy.hpp), as the TEB baseline: the same bands and
  // selection, each band optimised with the capsizing hook (cap.homotopy_classes = 1:
  // one band).
  HomotopyConfig homotopy;

  // The robot model [w, l, h] the planner uses: "contact" (the robot file's contact
  // rectangle) or "paper" (the paper's body size; robot_model.hpp).
  std::string model = "contact";

  // "capbench": the defaults above. "paper": CAP as the paper writes it, on TEB's own
  // weights (TebPlannerConfig's: velocity 2, acceleration 1) and solver: Eq. 8 exactly
  // (tip_margin 0), f_theta alone (no tilt-excess or segment-rise term, our
  // additions), the contact-plane normal of Eq. 9 (normal = contact_plane), the
  // contact model (cap.model = paper gives the paper's body size).
  // Throws InputError("<cli>", "cap.preset", ...) for another name.
  static CapConfig preset(const std::string& name);
  static std::vector<std::string> preset_names() { return {"capbench", "paper"}; }

  // Every field above (TebConfig's and the normal field's without a prefix of their
  // own: cap.dt_ref, cap.variogram_range_cells), once; preset first, so that setting
  // the saved keys in order rebuilds the config.
  void fields(settings::Visitor& v);

  // --set KEY=VALUE; KEY as above without "cap." (cap.band_lm = 0 | 1 is read as
  // cap.solver = ceres | band_lm, the spelling of the previous release; "preset"
  // replaces the whole config by preset(VALUE)). Throws
  // InputError("<cli>", "cap.KEY", rule) for an unknown key or a bad value.
  void set(const std::string& key, const std::string& value);
  // Throws InputError("<config>", "cap.<field>", rule).
  void validate() const;
  // Keys as in set(); unknown keys are an error.
  static CapConfig from_yaml(const YamlReader& r);
  static std::vector<std::string> keys();
};

// Tilt [rad] above which no heading is traversable for `m` with `tip_margin`:
// L = sqrt(w^2 + l^2) / 2 (O_g at a corner of the contact rectangle), less the margin.
double none_tilt(const RobotModel& m, double tip_margin);

// Per-pose diagnostics of the last plan.
struct CapPoseInfo {
  double t = 0.0;       // [s] from the first pose
  double z = 0.0;       // [m]
  double roll = 0.0, pitch = 0.0;  // [rad]
  double H = 1.0;       // Eq. 8 generalised: 1 traversable, 0 not
  double stability_margin = 0.0;  // [rad], Eq. 1
};

class CapPlanner final : public LocalPlanner {
 public:
  CapPlanner(const RobotModel& model, const CapConfig& config);

  std::string name() const override { return "cap"; }
  PlanResult plan(const PlanningProblem& problem) override;
  void reset() override;
  MotionLimits limits() const override {
    return {cfg_.teb.v_max, cfg_.teb.v_max_backwards, cfg_.teb.a_max, cfg_.teb.omega_max};
  }

  const std::vector<CapPoseInfo>& diagnostics() const { return diag_; }
  const CapConfig& config() const { return cfg_; }
  const RobotModel& model() const { return model_; }
  // Timings of the last plan [ms]: normal field construction and optimisation.
  double field_ms() const { return field_ms_; }
  double solve_ms() const { return solve_ms_; }
  // The goal the last plan aimed at: the problem's goal, or the local goal of
  // local_goal.hpp when it lay beyond the lookahead or the map.
  const Pose2& local_goal() const { return local_goal_; }
  bool goal_clamped() const { return goal_clamped_; }
  // Every band of the last plan (homotopy.hpp) and the selected one.
  const HomotopyPlanner& homotopy() const { return homotopy_; }

 private:
  RobotModel model_;
  CapConfig cfg_;
  HomotopyPlanner homotopy_;
  std::vector<CapPoseInfo> diag_;
  double field_ms_ = 0.0, solve_ms_ = 0.0;
  Pose2 local_goal_;
  bool goal_clamped_ = false;
};

}  // namespace capbench
