#pragma once
// The paper's episode metrics, as pure functions of a recorded time series, so they
// can be checked on synthetic series with known answers.
//
// Definitions (all over the samples of one episode):
//   Upsilon [rad] = max_t |pitch(t)| + max_t |roll(t)|: the sum of the peak absolute
//     deviations of pitch and roll from level (Table I of the paper). Roll and pitch
//     are the ground-truth body angles as an IMU reads them (deviation from level, ZYX
//     convention), not angles relative to the local ground: on a uniform 20 deg slope
//     a robot driving straight up has Upsilon = 0.35 rad.
//   T [s] = time of the first sample within eta [m] (planar distance) of the goal,
//     or none when the goal was never reached.
//   path length [m] = planar polyline length through the sampled positions.
//   minimum stability margin [rad] = min over samples of Eq. 1 (stability_margin).
//   time with H = 0 [s] = total duration during which the robot's heading was outside
//     the traversable set of its ground plane (sample-and-hold: sample k covers
//     [t_k, t_{k+1})).
//   stuck = the first time t at which the planar distance between the positions at
//     t and at t - window is below progress [m] although a speed of at least
//     cmd_threshold was commanded at every sample of that window (net progress, as
//     the simulator's own stuck event measures it: rocking back and forth is stuck).
#include <optional>
#include <vector>

namespace capbench {

// One sample of an episode [s, m, rad, m/s, rad/s].
struct EpisodeSample {
  double t = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  double v = 0.0, omega = 0.0;
  double cmd_v = 0.0, cmd_omega = 0.0;
  double stability_margin = 0.0;  // [rad] Eq. 1 at the current ground plane and heading
  double H = 1.0;                 // 1: heading traversable, 0: not
};

using TimeSeries = std::vector<EpisodeSample>;

double max_abs_roll(const TimeSeries& s);   // [rad]; 0 for an empty series
double max_abs_pitch(const TimeSeries& s);  // [rad]
double upsilon(const TimeSeries& s);        // [rad] max|pitch| + max|roll|
std::optional<double> time_to_goal(const TimeSeries& s, double goal_x, double goal_y, double eta);
double path_length(const TimeSeries& s);            // [m] planar
double min_stability_margin(const TimeSeries& s);   // [rad]; +inf for an empty series
double time_with_h_zero(const TimeSeries& s);       // [s]
// Commanded speeds below cmd_threshold [m/s] count as "not commanded".
std::optional<double> detect_stuck(const TimeSeries& s, double window_s, double progress_m,
                                   double cmd_threshold = 0.05);

struct LatencyStats {
  int count = 0;
  double mean = 0.0, p95 = 0.0, max = 0.0;  // same unit as the input
};
// p95 by the nearest-rank method (the ceil(0.95 n)-th smallest value).
LatencyStats latency_stats(std::vector<double> values);

}  // namespace capbench
