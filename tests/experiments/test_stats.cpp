// The paired statistics (stats.hpp): hand-computed values, and a worked example checked
// against SciPy (Debian's python3-scipy, an independent implementation) to 1e-9.
#include "capbench/experiments/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_cli.hpp"

namespace capbench {
namespace {

using namespace stats;

TEST(Stats, WilsonByHand) {
  // 0 of 5: lo 0, hi = z^2/n / (1 + z^2/n) = z^2 / (n + z^2).
  const Interval a = wilson(0, 5);
  EXPECT_DOUBLE_EQ(a.lo, 0.0);
  EXPECT_NEAR(a.hi, kZ975 * kZ975 / (5.0 + kZ975 * kZ975), 1e-15);
  // Symmetric about 1/2 for k = n/2.
  const Interval b = wilson(10, 20);
  EXPECT_NEAR(b.lo + b.hi, 1.0, 1e-15);
  const Interval c = wilson(3, 0);
  EXPECT_EQ(c.lo, 0.0);
  EXPECT_EQ(c.hi, 1.0);
}

TEST(Stats, McNemarByHand) {
  // b = 6, c = 1: 2 P(X <= 1 | 7, 1/2) = 2 (1 + 7) / 128 = 0.125.
  const McNemar m = mcnemar_exact(6, 1, 48);
  EXPECT_NEAR(m.p, 0.125, 1e-15);
  EXPECT_NEAR(m.diff, 5.0 / 48.0, 1e-15);
  EXPECT_EQ(mcnemar_exact(3, 3, 10).p, 1.0);
  EXPECT_EQ(mcnemar_exact(0, 0, 10).p, 1.0);
  // 0 vs 5: 2 / 32.
  EXPECT_NEAR(mcnemar_exact(0, 5, 5).p, 0.0625, 1e-15);
  // Large n does not underflow: 0 of 2000 discordant pairs one way.
  EXPECT_GE(mcnemar_exact(0, 2000, 2000).p, 0.0);
  EXPECT_LT(mcnemar_exact(0, 2000, 2000).p, 1e-300);
}

TEST(Stats, SignedRankExactByHand) {
  // All five positive: W+ = 15, p = 2 P(W+ >= 15) = 2 / 32.
  SignedRank s = wilcoxon_signed_rank({1, 2, 3, 4, 5});
  EXPECT_TRUE(s.exact);
  EXPECT_EQ(s.w_plus, 15.0);
  EXPECT_EQ(s.statistic, 0.0);
  EXPECT_NEAR(s.p, 0.0625, 1e-15);
  EXPECT_EQ(s.rank_biserial, 1.0);
  // One negative of rank 1: W+ = 14; sums >= 14 of {1..5}: {all}, {2,3,4,5}: p = 2 * 2 / 32.
  s = wilcoxon_signed_rank({-1, 2, 3, 4, 5});
  EXPECT_EQ(s.w_minus, 1.0);
  EXPECT_NEAR(s.p, 0.125, 1e-15);
  EXPECT_NEAR(s.rank_biserial, 13.0 / 15.0, 1e-15);
  EXPECT_EQ(s.median_diff, 3.0);
  // Balanced: W+ = W- -> p = 1.
  s = wilcoxon_signed_rank({1, -2, -3, 4});  // W+ = 5, W- = 5
  EXPECT_EQ(s.p, 1.0);
  // A zero forces the normal approximation; all zero -> nothing to test.
  EXPECT_FALSE(wilcoxon_signed_rank({0, 1, 2}).exact);
  s = wilcoxon_signed_rank({0, 0});
  EXPECT_EQ(s.n, 0);
  EXPECT_EQ(s.p, 1.0);
}

TEST(Stats, HolmByHand) {
  // Sorted 0.01, 0.03, 0.04 -> 3 x 0.01, 2 x 0.03, max(0.06, 1 x 0.04).
  const std::vector<double> h = holm({0.01, 0.04, 0.03});
  EXPECT_NEAR(h[0], 0.03, 1e-15);
  EXPECT_NEAR(h[1], 0.06, 1e-15);
  EXPECT_NEAR(h[2], 0.06, 1e-15);
  EXPECT_EQ(holm({0.9, 0.8})[0], 1.0);
}

TEST(Stats, PairsNeededByHand) {
  // psi = 0.2, delta = 0.1: (1.96 sqrt(0.2) + 0.8416 sqrt(0.19))^2 / 0.01.
  const double root = kZ975 * std::sqrt(0.2) + kZ80 * std::sqrt(0.19);
  EXPECT_EQ(*mcnemar_pairs_needed(15, 5, 100), static_cast<int>(std::ceil(root * root / 0.01)));
  EXPECT_FALSE(mcnemar_pairs_needed(4, 4, 100).has_value());
}

// Debian's interpreter first: it is the one python3-scipy installs into.
std::string python() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

TEST(Stats, AgreesWithScipyOnAWorkedExample) {
  if (testing::run_command(python() + " -c 'import scipy.stats' >/dev/null").code != 0)
    GTEST_SKIP() << "python3-scipy is not installed (scripts/install-deps.sh installs it)";
  // Exact case: 14 untied, non-zero differences; approximate case: 60 with ties and zeros.
  const std::vector<double> exact_d = {0.31, -0.12, 0.44, 0.05, -0.27, 0.62, 0.18, 0.09, -0.03, 0.51, 0.22, -0.39, 0.74, 0.15};
  std::vector<double> approx_d;
  for (int i = 0; i < 60; ++i) approx_d.push_back(((i * 37) % 23 - 9) * 0.25);  // repeats and zeros
  const auto list = [](const std::vector<double>& v) {
    std::ostringstream o;
    o.precision(17);
    o << "[";
    for (std::size_t i = 0; i < v.size(); ++i) o << (i ? "," : "") << v[i];
    return o.str() + "]";
  };
  const std::vector<std::pair<int, int>> binom = {{9, 2}, {30, 15}, {0, 7}, {120, 95}};
  const std::vector<std::pair<int, int>> props = {{7, 20}, {0, 10}, {10, 10}, {1, 3}};
  const std::vector<double> family = {0.012, 0.3, 0.04, 0.001, 0.2};
  std::ostringstream py;
  py << "import json, scipy.stats as st\n"
     << "ex = st.wilcoxon(" << list(exact_d) << ", method='exact')\n"
     << "ap = st.wilcoxon(" << list(approx_d) << ", method='approx', zero_method='wilcox', correction=False)\n"
     << "bn = [st.binomtest(min(b, c), b + c, 0.5).pvalue for b, c in " << "[(9,2),(30,15),(0,7),(120,95)]]\n"
     << "ws = [list(st.binomtest(k, n).proportion_ci(0.95, 'wilson')) for k, n in [(7,20),(0,10),(10,10),(1,3)]]\n"
     << "p = " << list(family) << "\n"
     // Holm by its definition, written independently of stats.cpp's loop.
     << "o = sorted(range(len(p)), key=lambda i: p[i]); m = len(p); h = [0.0] * m; run = 0.0\n"
     << "for r, i in enumerate(o):\n"
     << "    run = max(run, min(1.0, (m - r) * p[i])); h[i] = run\n"
     << "print(json.dumps({'ex': [float(ex.statistic), float(ex.pvalue)], 'ap': [float(ap.statistic), float(ap.pvalue)],"
     << " 'bn': bn, 'ws': ws, 'holm': h}))\n";
  testing::TempDir d;
  const std::string script = d.write("ref.py", py.str());
  const auto r = testing::run_command(python() + " " + script);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ref = nlohmann::json::parse(r.out);

  const SignedRank ex = wilcoxon_signed_rank(exact_d);
  ASSERT_TRUE(ex.exact);
  EXPECT_NEAR(ex.statistic, ref["ex"][0].get<double>(), 1e-9);
  EXPECT_NEAR(ex.p, ref["ex"][1].get<double>(), 1e-9);
  const SignedRank ap = wilcoxon_signed_rank(approx_d);
  ASSERT_FALSE(ap.exact);
  EXPECT_GT(ap.zeros, 0);
  EXPECT_NEAR(ap.statistic, ref["ap"][0].get<double>(), 1e-9);
  EXPECT_NEAR(ap.p, ref["ap"][1].get<double>(), 1e-9);
  for (std::size_t i = 0; i < binom.size(); ++i)
    EXPECT_NEAR(mcnemar_exact(binom[i].first, binom[i].second, 500).p, ref["bn"][i].get<double>(), 1e-9) << i;
  for (std::size_t i = 0; i < props.size(); ++i) {
    const Interval w = wilson(props[i].first, props[i].second);
    EXPECT_NEAR(w.lo, ref["ws"][i][0].get<double>(), 1e-9) << i;
    EXPECT_NEAR(w.hi, ref["ws"][i][1].get<double>(), 1e-9) << i;
  }
  const std::vector<double> h = holm(family);
  for (std::size_t i = 0; i < family.size(); ++i) EXPECT_NEAR(h[i], ref["holm"][i].get<double>(), 1e-12) << i;
}

}  // namespace
}  // namespace capbench
