#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "capbench/baselines/dubins.hpp"
#include "capbench/baselines/hybrid_astar.hpp"

using namespace capbench;

namespace {

const std::vector<DubinsWord> kWords = {DubinsWord::kLSL, DubinsWord::kRSR, DubinsWord::kLSR,
                                        DubinsWord::kRSL, DubinsWord::kRLR, DubinsWord::kLRL};

// Consecutive samples of one segment lie on a circle of radius r tangent to both
// headings (chord 2 r sin(|dyaw| / 2) along the mean heading) or on a straight line
// along the heading.
void expect_on_arcs(const std::vector<Pose2>& s, double r) {
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double dyaw = wrap_angle(s[k].yaw - s[k - 1].yaw);
    const double chord = std::hypot(s[k].x - s[k - 1].x, s[k].y - s[k - 1].y);
    const double dir = std::atan2(s[k].y - s[k - 1].y, s[k].x - s[k - 1].x);
    if (std::abs(dyaw) < 1e-12) {
      EXPECT_NEAR(wrap_angle(dir - s[k - 1].yaw), 0.0, 1e-9) << "sample " << k;
    } else {
      EXPECT_NEAR(chord, 2.0 * r * std::sin(0.5 * std::abs(dyaw)), 1e-9) << "sample " << k;
      EXPECT_NEAR(wrap_angle(dir - (s[k - 1].yaw + 0.5 * dyaw)), 0.0, 1e-9) << "sample " << k;
    }
  }
}

}  // namespace

TEST(Dubins, StraightAheadIsTheDistance) {
  const DubinsPath p = dubins_shortest({1, 2, 0.3}, {1 + 4 * std::cos(0.3), 2 + 4 * std::sin(0.3), 0.3}, 0.5);
  EXPECT_NEAR(p.length_m(), 4.0, 1e-9);
  EXPECT_NEAR(p.lengths_m[0], 0.0, 1e-9);
  EXPECT_NEAR(p.lengths_m[2], 0.0, 1e-9);
}

TEST(Dubins, UTurnsAndAQuarterTurnAreSingleArcs) {
  const double r = 0.476;
  // Half circle to the left, to the right, and a left quarter circle: pi r, pi r, pi r / 2.
  const DubinsPath l = dubins_shortest({0, 0, 0}, {0, 2 * r, M_PI}, r);
  EXPECT_NEAR(l.length_m(), M_PI * r, 1e-9);
  EXPECT_EQ(dubins_word_name(l.word).front(), 'L');
  const DubinsPath rr = dubins_shortest({0, 0, 0}, {0, -2 * r, M_PI}, r);
  EXPECT_NEAR(rr.length_m(), M_PI * r, 1e-9);
  EXPECT_EQ(dubins_word_name(rr.word).front(), 'R');
  EXPECT_NEAR(dubins_shortest({0, 0, 0}, {r, r, M_PI / 2}, r).length_m(), 0.5 * M_PI * r, 1e-9);
}

TEST(Dubins, HandBuiltLsrAndLrl) {
  const double r = 0.8, L = 3.0;
  // Left quarter turn, L straight, right quarter turn: (0,0,0) -> (2r, 2r + L, 0).
  const auto lsr = dubins_word_path({0, 0, 0}, {2 * r, 2 * r + L, 0}, r, DubinsWord::kLSR);
  ASSERT_TRUE(lsr.has_value());
  EXPECT_NEAR(lsr->lengths_m[0], 0.5 * M_PI * r, 1e-9);
  EXPECT_NEAR(lsr->lengths_m[1], L, 1e-9);
  EXPECT_NEAR(lsr->lengths_m[2], 0.5 * M_PI * r, 1e-9);
  EXPECT_EQ(dubins_shortest({0, 0, 0}, {2 * r, 2 * r + L, 0}, r).word, DubinsWord::kLSR);
  // Reversing the heading on the spot, (0,0,0) -> (0,0,pi): the left circles at (0, r) and
  // (0, -r) and the right circle at (sqrt(3) r, 0) touching both: a left turn of
  // pi/3, a right turn of 5 pi/3, a left turn of pi/3 (three mutually tangent circles,
  // the CCC case of Shkel and Lumelsky's classification).
  const auto lrl = dubins_word_path({0, 0, 0}, {0, 0, M_PI}, r, DubinsWord::kLRL);
  ASSERT_TRUE(lrl.has_value());
  EXPECT_NEAR(lrl->lengths_m[0], M_PI / 3 * r, 1e-9);
  EXPECT_NEAR(lrl->lengths_m[1], 5 * M_PI / 3 * r, 1e-9);
  EXPECT_NEAR(lrl->lengths_m[2], M_PI / 3 * r, 1e-9);
  // Two goals too far apart for three touching circles: no CCC word.
  EXPECT_FALSE(dubins_word_path({0, 0, 0}, {5 * r, 0, 0}, r, DubinsWord::kRLR).has_value());
  EXPECT_FALSE(dubins_word_path({0, 0, 0}, {5 * r, 0, 0}, r, DubinsWord::kLRL).has_value());
}

// Every word that exists ends at the goal pose; the samples lie on arcs of the radius;
// the shortest equals OMPL's Reeds-Shepp length whenever that curve drives forwards only
// (a forward Reeds-Shepp curve is a Dubins path, and none is shorter than the RS optimum).
TEST(Dubins, EveryWordEndsAtTheGoalOnArcsOfTheRadius) {
  const double r = 0.7;
  int forward_rs = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j)
      for (int h = 0; h < 8; ++h) {
        const Pose2 from{0.3, -0.2, 0.4};
        const Pose2 to{-2.0 + 0.7 * i, -1.5 + 0.8 * j, -M_PI + h * M_PI / 4 + 0.1};
        for (DubinsWord w : kWords) {
          const auto p = dubins_word_path(from, to, r, w);
          if (!p) continue;
          const std::vector<Pose2> s = dubins_sample(from, *p, 0.05);
          ASSERT_GE(s.size(), 2u);
          EXPECT_NEAR(s.back().x, to.x, 1e-9) << dubins_word_name(w) << " i" << i << " j" << j << " h" << h;
          EXPECT_NEAR(s.back().y, to.y, 1e-9) << dubins_word_name(w);
          EXPECT_NEAR(wrap_angle(s.back().yaw - to.yaw), 0.0, 1e-9) << dubins_word_name(w);
          expect_on_arcs(s, r);
          double len = 0.0;
          for (std::size_t k = 1; k < s.size(); ++k) {
            const double ch = std::hypot(s[k].x - s[k - 1].x, s[k].y - s[k - 1].y);
            EXPECT_LE(ch, 0.05 + 1e-9);
            len += ch;
          }
          EXPECT_LE(len, p->length_m() + 1e-9);  // chords never exceed their arcs
        }
        const DubinsPath best = dubins_shortest(from, to, r);
        const ReedsSheppSamples rs = reeds_shepp_samples(from, to, r, 0.1);
        EXPECT_GE(best.length_m(), rs.length_m - 1e-6);
        if (rs.reverse_m < 1e-9) {
          ++forward_rs;
          EXPECT_NEAR(best.length_m(), rs.length_m, 1e-6) << "i" << i << " j" << j << " h" << h;
        }
      }
  EXPECT_GT(forward_rs, 20);  // the comparison above ran on enough cases to mean something
}
