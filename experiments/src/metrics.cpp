#include "capbench/experiments/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace capbench {

double max_abs_roll(const TimeSeries& s) {
  double m = 0.0;
  for (const auto& p : s) m = std::max(m, std::abs(p.roll));
  return m;
}

double max_abs_pitch(const TimeSeries& s) {
  double m = 0.0;
  for (const auto& p : s) m = std::max(m, std::abs(p.pitch));
  return m;
}

double upsilon(const TimeSeries& s) { return max_abs_pitch(s) + max_abs_roll(s); }

std::optional<double> time_to_goal(const TimeSeries& s, double goal_x, double goal_y, double eta) {
  for (const auto& p : s)
    if (std::hypot(p.x - goal_x, p.y - goal_y) <= eta) return p.t;
  return std::nullopt;
}

double path_length(const TimeSeries& s) {
  double l = 0.0;
  for (std::size_t k = 1; k < s.size(); ++k) l += std::hypot(s[k].x - s[k - 1].x, s[k].y - s[k - 1].y);
  return l;
}

double min_stability_margin(const TimeSeries& s) {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& p : s) m = std::min(m, p.stability_margin);
  return m;
}

double time_with_h_zero(const TimeSeries& s) {
  double t = 0.0;
  for (std::size_t k = 0; k + 1 < s.size(); ++k)
    if (s[k].H == 0.0) t += s[k + 1].t - s[k].t;
  return t;
}

std::optional<double> detect_stuck(const TimeSeries& s, double window_s, double progress_m, double cmd_threshold) {
  // anchor: the latest sample at or before t_k - window (monotone in k);
  // last_idle: the latest sample without a command.
  std::size_t anchor = 0;
  std::optional<std::size_t> last_idle;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (std::abs(s[k].cmd_v) < cmd_threshold) last_idle = k;
    if (s[k].t - s[0].t < window_s) continue;
    while (anchor + 1 < k && s[k].t - s[anchor + 1].t >= window_s) ++anchor;
    if (last_idle && *last_idle >= anchor) continue;
    if (std::hypot(s[k].x - s[anchor].x, s[k].y - s[anchor].y) < progress_m) return s[k].t;
  }
  return std::nullopt;
}

LatencyStats latency_stats(std::vector<double> v) {
  LatencyStats r;
  r.count = static_cast<int>(v.size());
  if (v.empty()) return r;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / static_cast<double>(v.size());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size())));
  r.p95 = v[std::max<std::size_t>(rank, 1) - 1];
  r.max = v.back();
  return r;
}

}  // namespace capbench
