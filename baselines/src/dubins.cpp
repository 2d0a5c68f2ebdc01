#include "capbench/baselines/dubins.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace capbench {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
// A squared length or cosine this far outside its range is rounding (a touching case
// such as a single quarter circle, whose straight has length 0), not "no solution".
constexpr double kRound = 1e-10;

// Into [0, 2 pi); a value a rounding error below 2 pi (a turn of zero computed as
// minus a few ulps) is 0, not a full circle.
double mod2pi(double a) {
  double m = a - kTwoPi * std::floor(a / kTwoPi);
  if (m >= kTwoPi - 1e-10) m = 0.0;
  return m;
}

// Turn direction of each segment: +1 left, -1 right, 0 straight.
std::array<int, 3> turns(DubinsWord w) {
  switch (w) {
    case DubinsWord::kLSL: return {1, 0, 1};
    case DubinsWord::kRSR: return {-1, 0, -1};
    case DubinsWord::kLSR: return {1, 0, -1};
    case DubinsWord::kRSL: return {-1, 0, 1};
    case DubinsWord::kRLR: return {-1, 1, -1};
    case DubinsWord::kLRL: return {1, -1, 1};
  }
  return {0, 0, 0};
}

// The pose after driving s [m] from p with turn direction `turn` on radius r.
Pose2 advance(const Pose2& p, int turn, double r, double s) {
  if (turn == 0) return {p.x + s * std::cos(p.yaw), p.y + s * std::sin(p.yaw), p.yaw};
  const double k = turn / r;
  const double yaw = p.yaw + k * s;
  return {p.x + (std::sin(yaw) - std::sin(p.yaw)) / k, p.y - (std::cos(yaw) - std::cos(p.yaw)) / k, yaw};
}

}  // namespace

std::string dubins_word_name(DubinsWord w) {
  switch (w) {
    case DubinsWord::kLSL: return "LSL";
    case DubinsWord::kRSR: return "RSR";
    case DubinsWord::kLSR: return "LSR";
    case DubinsWord::kRSL: return "RSL";
    case DubinsWord::kRLR: return "RLR";
    case DubinsWord::kLRL: return "LRL";
  }
  return "?";
}

std::optional<DubinsPath> dubins_word_path(const Pose2& from, const Pose2& to, double radius, DubinsWord word) {
  // Normalised frame: start at the origin, goal at (d, 0), radius 1; alpha and beta the
  // start and goal headings relative to the start-goal line.
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double d = std::hypot(dx, dy) / radius;
  const double theta = d > 0.0 ? std::atan2(dy, dx) : 0.0;
  const double a = mod2pi(from.yaw - theta), b = mod2pi(to.yaw - theta);
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  const double cab = std::cos(a - b);
  double t = 0.0, p = 0.0, q = 0.0;  // normalised segment lengths (turn angles for arcs)
  switch (word) {
    case DubinsWord::kLSL: {
      const double p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
      if (p2 < -kRound) return std::nullopt;
      const double phi = std::atan2(cb - ca, d + sa - sb);
      t = mod2pi(phi - a);
      p = std::sqrt(std::max(0.0, p2));
      q = mod2pi(b - phi);
      break;
    }
    case DubinsWord::kRSR: {
      const double p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
      if (p2 < -kRound) return std::nullopt;
      const double phi = std::atan2(ca - cb, d - sa + sb);
      t = mod2pi(a - phi);
      p = std::sqrt(std::max(0.0, p2));
      q = mod2pi(phi - b);
      break;
    }
    case DubinsWord::kLSR: {
      const double p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
      if (p2 < -kRound) return std::nullopt;
      p = std::sqrt(std::max(0.0, p2));
      const double phi = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
      t = mod2pi(phi - a);
      q = mod2pi(phi - b);
      break;
    }
    case DubinsWord::kRSL: {
      const double p2 = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
      if (p2 < -kRound) return std::nullopt;
      p = std::sqrt(std::max(0.0, p2));
      const double phi = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
      t = mod2pi(a - phi);
      q = mod2pi(b - phi);
      break;
    }
    case DubinsWord::kRLR: {
      const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
      if (std::abs(c) > 1.0 + kRound) return std::nullopt;
      p = mod2pi(kTwoPi - std::acos(std::clamp(c, -1.0, 1.0)));
      t = mod2pi(a - std::atan2(ca - cb, d - sa + sb) + 0.5 * p);
      q = mod2pi(a - b - t + p);
      break;
    }
    case DubinsWord::kLRL: {
      const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
      if (std::abs(c) > 1.0 + kRound) return std::nullopt;
      p = mod2pi(kTwoPi - std::acos(std::clamp(c, -1.0, 1.0)));
      t = mod2pi(-a - std::atan2(ca - cb, d + sa - sb) + 0.5 * p);
      q = mod2pi(b - a - t + p);
      break;
    }
  }
  DubinsPath out;
  out.word = word;
  out.radius_m = radius;
  out.lengths_m = {t * radius, p * radius, q * radius};
  return out;
}

DubinsPath dubins_shortest(const Pose2& from, const Pose2& to, double radius) {
  DubinsPath best;
  double best_len = std::numeric_limits<double>::infinity();
  for (DubinsWord w : {DubinsWord::kLSL, DubinsWord::kRSR, DubinsWord::kLSR, DubinsWord::kRSL, DubinsWord::kRLR,
                       DubinsWord::kLRL}) {
    const std::optional<DubinsPath> c = dubins_word_path(from, to, radius, w);
    if (c && c->length_m() < best_len) {
      best_len = c->length_m();
      best = *c;
    }
  }
  return best;
}

std::vector<Pose2> dubins_sample(const Pose2& from, const DubinsPath& path, double step) {
  const std::array<int, 3> tu = turns(path.word);
  std::vector<Pose2> out{{from.x, from.y, wrap_angle(from.yaw)}};
  Pose2 seg_start{from.x, from.y, from.yaw};
  for (int s = 0; s < 3; ++s) {
    const double len = path.lengths_m[s];
    if (len <= 0.0) continue;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 1; k <= n; ++k) {
      const Pose2 p = advance(seg_start, tu[s], path.radius_m, len * k / n);
      out.push_back({p.x, p.y, wrap_angle(p.yaw)});
    }
    seg_start = advance(seg_start, tu[s], path.radius_m, len);
  }
  return out;
}

}  // namespace capbench
