#include "capbench/experiments/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace capbench::stats {

Interval wilson(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = n, p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double binomial_two_sided_half(int k, int n) {
  if (n <= 0) return 1.0;
  const int lo = std::min(k, n - k);
  if (2 * lo >= n) return 1.0;  // k = n / 2: the observation is the distribution's centre
  // P(X <= lo) term by term in log space (n may be large enough for 2^-n to underflow).
  const double log_half_n = -n * std::log(2.0), lg_n1 = std::lgamma(n + 1.0);
  double cdf = 0.0;
  for (int i = 0; i <= lo; ++i) cdf += std::exp(lg_n1 - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) + log_half_n);
  return std::min(1.0, 2.0 * cdf);
}

McNemar mcnemar_exact(int a_only, int b_only, int pairs) {
  McNemar m;
  m.pairs = pairs;
  m.a_only = a_only;
  m.b_only = b_only;
  m.p = binomial_two_sided_half(a_only, a_only + b_only);
  m.diff = pairs > 0 ? static_cast<double>(a_only - b_only) / pairs : 0.0;
  return m;
}

namespace {

// Average ranks (1-based) of x, as scipy.stats.rankdata's "average".
std::vector<double> average_ranks(const std::vector<double>& x, std::vector<int>* tie_sizes) {
  const std::size_t n = x.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && x[order[j + 1]] == x[order[i]]) ++j;
    const double avg = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j + 1));
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = avg;
    if (j > i && tie_sizes) tie_sizes->push_back(static_cast<int>(j - i + 1));
    i = j + 1;
  }
  return r;
}

// The exact null distribution of W+ for n untied ranks: P(W+ = s), s = 0..n(n+1)/2,
// from the counts of subsets of {1..n} with sum s (exact in double up to n = 50).
std::vector<double> signed_rank_pmf(int n) {
  const int top = n * (n + 1) / 2;
  std::vector<double> c(static_cast<std::size_t>(top) + 1, 0.0);
  c[0] = 1.0;
  int reach = 0;
  for (int k = 1; k <= n; ++k) {
    reach += k;
    for (int s = reach; s >= k; --s) c[static_cast<std::size_t>(s)] += c[static_cast<std::size_t>(s - k)];
  }
  const double scale = std::ldexp(1.0, -n);
  for (double& v : c) v *= scale;
  return c;
}

}  // namespace

SignedRank wilcoxon_signed_rank(const std::vector<double>& d) {
  SignedRank s;
  if (d.empty()) return s;
  {
    std::vector<double> sorted = d;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t m = sorted.size();
    s.median_diff = m % 2 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  }
  std::vector<double> nz, mag;
  for (double v : d) {
    if (v == 0.0) {
      ++s.zeros;
      continue;
    }
    nz.push_back(v);
    mag.push_back(std::fabs(v));
  }
  s.n = static_cast<int>(nz.size());
  if (s.n == 0) return s;
  std::vector<int> ties;
  const std::vector<double> r = average_ranks(mag, &ties);
  for (std::size_t i = 0; i < nz.size(); ++i) (nz[i] > 0.0 ? s.w_plus : s.w_minus) += r[i];
  s.statistic = std::min(s.w_plus, s.w_minus);
  s.rank_biserial = (s.w_plus - s.w_minus) / (s.w_plus + s.w_minus);
  const double n = s.n;
  s.exact = s.n <= 50 && s.zeros == 0 && ties.empty();
  if (s.exact) {
    const std::vector<double> pmf = signed_rank_pmf(s.n);
    const auto wp = static_cast<std::size_t>(std::lround(s.w_plus));
    if (wp == (pmf.size() - 1) / 2) {
      s.p = 1.0;
    } else {
      double less = 0.0, greater = 0.0;
      for (std::size_t k = 0; k <= wp; ++k) less += pmf[k];
      for (std::size_t k = wp; k < pmf.size(); ++k) greater += pmf[k];
      s.p = std::clamp(2.0 * std::min(less, greater), 0.0, 1.0);
    }
    return s;
  }
  const double mean = n * (n + 1.0) * 0.25;
  double var = n * (n + 1.0) * (2.0 * n + 1.0);
  for (int t : ties) var -= 0.5 * t * (static_cast<double>(t) * t - 1.0);
  const double se = std::sqrt(var / 24.0);
  const double z = (s.statistic - mean) / se;
  s.p = se > 0.0 ? std::min(1.0, std::erfc(std::fabs(z) / std::sqrt(2.0))) : 1.0;
  return s;
}

std::vector<double> holm(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(m);
  double running = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - i) * p[order[i]]));
    out[order[i]] = running;
  }
  return out;
}

std::optional<int> mcnemar_pairs_needed(int a_only, int b_only, int pairs) {
  if (pairs <= 0 || a_only == b_only) return std::nullopt;
  const double psi = static_cast<double>(a_only + b_only) / pairs;
  const double delta = static_cast<double>(a_only - b_only) / pairs;
  const double root = kZ975 * std::sqrt(psi) + kZ80 * std::sqrt(std::max(0.0, psi - delta * delta));
  return static_cast<int>(std::ceil(root * root / (delta * delta)));
}

}  // namespace capbench::stats
