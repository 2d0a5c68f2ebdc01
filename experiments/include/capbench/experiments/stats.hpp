#pragma once
// The statistics of paired benchmark comparisons: planners run on the same (world,
// task, global source, repetition) see the same start and terrain, so their outcomes
// are compared pair by pair rather than as two independent samples.
//
//  - wilson(): the Wilson score interval of a success proportion.
//  - mcnemar_exact(): the exact (binomial) McNemar test on paired successes.
//  - wilcoxon_signed_rank(): the Wilcoxon signed-rank test on paired differences,
//    exact or by the normal approximation following SciPy 1.10's rules (see below),
//    with the matched-pairs rank-biserial correlation as its effect size.
//  - holm(): Holm's step-down adjustment of a family of p-values.
//  - mcnemar_pairs_needed(): pairs needed for McNemar's test to detect a difference.
// Every p-value is two-sided. Checked against SciPy on worked examples
// (tests/experiments/test_stats.cpp).
#include <optional>
#include <vector>

namespace capbench::stats {

// Standard normal quantiles used throughout: 97.5 % (two-sided 5 %) and 80 % (power).
constexpr double kZ975 = 1.959963984540054;
constexpr double kZ80 = 0.8416212335729143;

struct Interval {
  double lo = 0.0, hi = 0.0;
};
// Wilson's score interval for k successes of n at the given z (95 % by default);
// [0, 1] for n == 0.
Interval wilson(int k, int n, double z = kZ975);

// Two-sided exact binomial test of k successes of n at p = 1/2:
// min(1, 2 P(X <= min(k, n - k))), 1 for n == 0.
double binomial_two_sided_half(int k, int n);

struct McNemar {
  int pairs = 0;   // pairs compared
  int a_only = 0;  // pairs where only A succeeded (b)
  int b_only = 0;  // pairs where only B succeeded (c)
  double p = 1.0;  // exact two-sided p (binomial on the b + c discordant pairs)
  // Effect size: the paired difference of success rates, (b - c) / pairs (A minus B).
  double diff = 0.0;
};
McNemar mcnemar_exact(int a_only, int b_only, int pairs);

struct SignedRank {
  int n = 0;            // non-zero differences used
  int zeros = 0;        // differences exactly zero (dropped, SciPy's "wilcox")
  double w_plus = 0.0;  // rank sum of the positive differences
  double w_minus = 0.0;
  double statistic = 0.0;  // min(w_plus, w_minus), SciPy's two-sided statistic
  double p = 1.0;          // two-sided
  bool exact = false;      // the exact null distribution (else the normal approximation)
  // Matched-pairs rank-biserial correlation (w_plus - w_minus) / (w_plus + w_minus),
  // in [-1, 1]: +1 when every difference is positive.
  double rank_biserial = 0.0;
  double median_diff = 0.0;  // median of all differences (zeros included)
};
// d: the paired differences (A - B). Exact when 1 <= n <= 50 and there are no zeros and
// no ties among |d| (SciPy 1.10 uses the exact distribution for n <= 50 without zeros,
// truncating tied half ranks; we take the normal approximation instead there); otherwise
// the normal approximation with zeros dropped, SciPy's tie correction and no continuity
// correction. p = 1 and n = 0 when every difference is zero or d is empty.
SignedRank wilcoxon_signed_rank(const std::vector<double>& d);

// Holm's step-down adjusted p-values, in the input's order: the i-th smallest p times
// (m - i + 1), made monotone and capped at 1.
std::vector<double> holm(const std::vector<double>& p);

// Total pairs for the exact McNemar test at two-sided level 0.05 and power 0.8 to detect
// the observed difference (b - c) / pairs given the observed discordant fraction
// (b + c) / pairs (Connor 1987's normal approximation):
//   N = (z_{0.975} sqrt(psi) + z_{0.8} sqrt(psi - delta^2))^2 / delta^2.
// nullopt when the observed difference is zero (no difference to resolve).
std::optional<int> mcnemar_pairs_needed(int a_only, int b_only, int pairs);

}  // namespace capbench::stats
