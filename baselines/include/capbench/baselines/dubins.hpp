#pragma once
// Dubins curves (Dubins 1957): the shortest forward-only path of bounded curvature
// between two planar poses is one of six words of at most three segments, each a left
// arc (L), a right arc (R) of the minimum radius or a straight (S): LSL, RSR, LSR, RSL,
// RLR, LRL. The segment lengths of each word have closed forms (Shkel and Lumelsky,
// "Classification of the Dubins set", Robotics and Autonomous Systems 34, 2001;
// LaValle, Planning Algorithms, section 15.3.1), in the frame that puts the start at the
// origin and the goal on the +x axis, lengths scaled by the radius.
//
// Uneven-Planner's kino A* shoots a Dubins curve to the goal; Debian's OMPL
// DubinsStateSpace aborts on an assertion, hence this one of our own.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "capbench/worlds/pose.hpp"

namespace capbench {

enum class DubinsWord { kLSL, kRSR, kLSR, kRSL, kRLR, kLRL };
std::string dubins_word_name(DubinsWord w);  // "LSL", ...

struct DubinsPath {
  DubinsWord word = DubinsWord::kLSL;
  std::array<double, 3> lengths_m{0.0, 0.0, 0.0};  // [m] arc length of each segment, >= 0
  double radius_m = 1.0;
  double length_m() const { return lengths_m[0] + lengths_m[1] + lengths_m[2]; }
};

// The path of one word from `from` to `to` with turning radius `radius` [m] (> 0), or
// nothing where that word has no solution.
std::optional<DubinsPath> dubins_word_path(const Pose2& from, const Pose2& to, double radius, DubinsWord word);
// The shortest of the six words (ties: the first in the order above). Every pair of
// poses has one.
DubinsPath dubins_shortest(const Pose2& from, const Pose2& to, double radius);

// Poses along `path` from `from`, at most `step` [m] apart, both ends and every segment
// joint included (a sample never spans two segments); the last pose is `to`'s position
// up to rounding, its yaw wrapped to (-pi, pi].
std::vector<Pose2> dubins_sample(const Pose2& from, const DubinsPath& path, double step);

}  // namespace capbench
