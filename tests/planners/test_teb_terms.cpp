// Gradient check per cost term: Ceres' automatic derivatives against central finite
// differences of our own and against Ceres' numeric differentiation.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "capbench/planners/teb_terms.hpp"

namespace capbench {
namespace {

namespace tt = teb_terms;

// Compares the Jacobians of AutoDiff and central differences at `x` (one vector per block).
template <typename Functor, int R, int... N>
void check(const Functor& f, std::vector<std::vector<double>> x, double tol = 1e-6) {
  // Each cost function owns (and deletes) its copy of the functor.
  ceres::AutoDiffCostFunction<Functor, R, N...> ad(new Functor(f));
  ceres::NumericDiffCostFunction<Functor, ceres::CENTRAL, R, N...> nd(new Functor(f));
  constexpr std::array<int, sizeof...(N)> sizes = {N...};
  std::vector<const double*> params;
  for (auto& b : x) params.push_back(b.data());
  std::vector<std::vector<double>> ja(sizes.size()), jn(sizes.size());
  std::vector<double*> pa, pn;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    ja[b].resize(R * sizes[b]);
    jn[b].resize(R * sizes[b]);
    pa.push_back(ja[b].data());
    pn.push_back(jn[b].data());
  }
  std::array<double, R> ra{}, rn{};
  ASSERT_TRUE(ad.Evaluate(params.data(), ra.data(), pa.data()));
  ASSERT_TRUE(nd.Evaluate(params.data(), rn.data(), pn.data()));
  double nonzero = 0;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < sizes[b]; ++i) {
      // Our own central difference, step h.
      const double h = 1e-6;
      std::vector<std::vector<double>> xp = x, xm = x;
      xp[b][static_cast<std::size_t>(i)] += h;
      xm[b][static_cast<std::size_t>(i)] -= h;
      std::vector<const double*> pp, pm;
      for (auto& v : xp) pp.push_back(v.data());
      for (auto& v : xm) pm.push_back(v.data());
      std::array<double, R> rp{}, rm{};
      ASSERT_TRUE(ad.Evaluate(pp.data(), rp.data(), nullptr));
      ASSERT_TRUE(ad.Evaluate(pm.data(), rm.data(), nullptr));
      for (int r = 0; r < R; ++r) {
        const double fd = (rp[static_cast<std::size_t>(r)] - rm[static_cast<std::size_t>(r)]) / (2 * h);
        const double a = ja[b][static_cast<std::size_t>(r * sizes[b] + i)];
        const double n = jn[b][static_cast<std::size_t>(r * sizes[b] + i)];
        EXPECT_NEAR(a, fd, tol * std::max(1.0, std::abs(fd))) << "block " << b << " param " << i << " residual " << r;
        EXPECT_NEAR(a, n, tol * std::max(1.0, std::abs(n))) << "block " << b << " param " << i << " residual " << r;
        nonzero += std::abs(a);
      }
    }
  }
  EXPECT_GT(nonzero, 0.0);  // the check point is where the term is active
}

TEST(TebTermGradients, Time) { check<tt::TimeTerm, 1, 1>({1.3}, {{0.37}}); }

TEST(TebTermGradients, Kinematics) {
  // Moving backwards and off the bisector, so both residuals are active.
  check<tt::KinematicsTerm, 2, 3, 3>({31.6, 1.0}, {{0.1, 0.2, 0.3}, {-0.2, 0.35, 0.9}});
}

TEST(TebTermGradients, VelocityForwardAndBackward) {
  const tt::VelocityTerm f{3.16, 1.0, 0.8, 0.2, 1.0, 0.05};
  check<tt::VelocityTerm, 2, 3, 3, 1>(f, {{0.0, 0.0, 0.2}, {0.4, 0.15, 0.9}, {0.3}});
  check<tt::VelocityTerm, 2, 3, 3, 1>(f, {{0.0, 0.0, 0.2}, {-0.3, -0.05, -0.6}, {0.25}});
}

TEST(TebTermGradients, Acceleration) {
  const tt::AccelerationTerm f{3.16, 1.0, 0.5, 1.0, 0.05};
  check<tt::AccelerationTerm, 2, 3, 3, 3, 1, 1>(f, {{0, 0, 0.1}, {0.1, 0.01, 0.2}, {0.45, 0.1, 0.8}, {0.3}, {0.28}});
}

TEST(TebTermGradients, BoundaryAcceleration) {
  check<tt::BoundaryAccelerationTerm, 2, 3, 3, 1>({3.16, 1.0, 0.5, 1.0, 0.05, 0.1, 0.0, true},
                                                 {{0, 0, 0.1}, {0.3, 0.05, 0.7}, {0.3}});
  check<tt::BoundaryAccelerationTerm, 2, 3, 3, 1>({3.16, 1.0, 0.5, 1.0, 0.05, 0.0, 0.0, false},
                                                 {{0, 0, 0.1}, {0.3, 0.05, 0.7}, {0.3}});
}

TEST(TebTermGradients, Obstacle) {
  check<tt::ObstacleTerm, 1, 3>({7.07, 1.0, 0.5, 0.5, 0.05}, {{1.2, 0.8, 0.4}});
}

TEST(TebTermGradients, ViaPoint) { check<tt::ViaPointTerm, 2, 3>({1.0, 2.0, -1.0}, {{1.5, -0.7, 0.1}}); }

TEST(TebTermGradients, Capsize) {
  check<tt::CapsizeTerm, 2, 3>({10.0, 1.2, 0.0}, {{0.0, 0.0, 0.3}});
  // Across the +-pi seam the wrapped difference keeps a unit slope.
  check<tt::CapsizeTerm, 2, 3>({10.0, 3.0, 10.0}, {{0.0, 0.0, -3.0}});
}

}  // namespace
}  // namespace capbench
