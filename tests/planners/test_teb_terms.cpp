// Gradient check per cost term: Ceres' automatic derivatives against central finite
// differences of our own and against Ceres' numeric differentiation; and the solver's
// hand-written Jacobians (teb_terms::analytic) against both the automatic derivative
// and central differences, at the points above and at seeded random points (active
// and inactive hinges, forward and backward motion).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <typeinfo>
#include <vector>

#include "capbench/planners/cap_terms.hpp"
#include "capbench/planners/teb_terms.hpp"

namespace capbench {
namespace {

namespace tt = teb_terms;

// Central differences (step h) of `cost`'s residuals in parameter i of block b at x.
template <int R>
std::array<double, R> central_difference(const ceres::CostFunction& cost, const std::vector<std::vector<double>>& x,
                                         std::size_t b, int i, double h) {
  std::vector<std::vector<double>> xp = x, xm = x;
  xp[b][static_cast<std::size_t>(i)] += h;
  xm[b][static_cast<std::size_t>(i)] -= h;
  std::vector<const double*> pp, pm;
  for (auto& v : xp) pp.push_back(v.data());
  for (auto& v : xm) pm.push_back(v.data());
  std::array<double, R> rp{}, rm{}, d{};
  EXPECT_TRUE(cost.Evaluate(pp.data(), rp.data(), nullptr));
  EXPECT_TRUE(cost.Evaluate(pm.data(), rm.data(), nullptr));
  for (std::size_t r = 0; r < static_cast<std::size_t>(R); ++r) d[r] = (rp[r] - rm[r]) / (2 * h);
  return d;
}

// Jacobian storage for a cost function with blocks of `sizes`, every entry `fill`, and
// the pointer array Ceres' Evaluate takes.
struct JacobianBuffers {
  std::vector<std::vector<double>> j;
  std::vector<double*> ptr;
  template <std::size_t B>
  JacobianBuffers(const std::array<int, B>& sizes, int residuals, double fill) : j(B) {
    for (std::size_t b = 0; b < B; ++b) {
      j[b].assign(static_cast<std::size_t>(residuals * sizes[b]), fill);
      ptr.push_back(j[b].data());
    }
  }
};

// Compares the Jacobians of AutoDiff and central differences at `x` (one vector per block).
template <typename Functor, int R, int... N>
void check(const Functor& f, std::vector<std::vector<double>> x, double tol = 1e-6) {
  // Each cost function owns (and deletes) its copy of the functor.
  ceres::AutoDiffCostFunction<Functor, R, N...> ad(new Functor(f));
  ceres::NumericDiffCostFunction<Functor, ceres::CENTRAL, R, N...> nd(new Functor(f));
  constexpr std::array<int, sizeof...(N)> sizes = {N...};
  std::vector<const double*> params;
  for (auto& b : x) params.push_back(b.data());
  JacobianBuffers bufa(sizes, R, 0.0), bufn(sizes, R, 0.0);
  auto& ja = bufa.j;
  auto& jn = bufn.j;
  std::array<double, R> ra{}, rn{};
  ASSERT_TRUE(ad.Evaluate(params.data(), ra.data(), bufa.ptr.data()));
  ASSERT_TRUE(nd.Evaluate(params.data(), rn.data(), bufn.ptr.data()));
  double nonzero = 0;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < sizes[b]; ++i) {
      const std::array<double, R> d = central_difference<R>(ad, x, b, i, 1e-6);  // our own, step 1e-6
      for (int r = 0; r < R; ++r) {
        const double fd = d[static_cast<std::size_t>(r)];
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

// The analytic cost function `Cost` of functor `f`: residuals equal to the functor's
// (through AutoDiff) to rounding, Jacobians equal to AutoDiff's to rounding and to
// central differences of its own residuals. Returns the sum of |J| (to see that the
// point exercises the Jacobian).
template <typename Functor, typename Cost, int R, int... N>
double check_analytic(const Functor& f, std::vector<std::vector<double>> x) {
  ceres::AutoDiffCostFunction<Functor, R, N...> ad(new Functor(f));
  const Cost an(f);
  std::ostringstream where;
  where << typeid(Cost).name() << " at";
  for (const auto& b : x)
    for (double v : b) where << ' ' << v;
  SCOPED_TRACE(where.str());
  constexpr std::array<int, sizeof...(N)> sizes = {N...};
  std::vector<const double*> params;
  for (auto& b : x) params.push_back(b.data());
  JacobianBuffers bufa(sizes, R, 0.0), bufn(sizes, R, -7.0);  // -7: every entry must be written
  auto& ja = bufa.j;
  auto& jn = bufn.j;
  std::array<double, R> ra{}, rn{};
  EXPECT_TRUE(ad.Evaluate(params.data(), ra.data(), bufa.ptr.data()));
  EXPECT_TRUE(an.Evaluate(params.data(), rn.data(), bufn.ptr.data()));
  // The same functor at T = double and at T = Jet: equal to rounding (Jet arithmetic may
  // contract or order operations differently).
  for (int r = 0; r < R; ++r) {
    const double want = ra[static_cast<std::size_t>(r)];
    EXPECT_NEAR(rn[static_cast<std::size_t>(r)], want, 1e-13 * std::max(1.0, std::abs(want))) << r;
  }
  double sum = 0;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    for (int i = 0; i < sizes[b]; ++i) {
      const std::array<double, R> d = central_difference<R>(an, x, b, i, 1e-6);
      for (int r = 0; r < R; ++r) {
        const std::size_t e = static_cast<std::size_t>(r * sizes[b] + i);
        const double fd = d[static_cast<std::size_t>(r)];
        EXPECT_NEAR(jn[b][e], ja[b][e], 1e-10 * std::max(1.0, std::abs(ja[b][e])))
            << "vs autodiff: block " << b << " param " << i << " residual " << r;
        EXPECT_NEAR(jn[b][e], fd, 1e-6 * std::max(1.0, std::abs(fd)))
            << "vs central differences: block " << b << " param " << i << " residual " << r;
        sum += std::abs(jn[b][e]);
      }
    }
  }
  // Without Jacobians requested, and with only some blocks requested, the residuals stay the same.
  std::array<double, R> r0{};
  EXPECT_TRUE(an.Evaluate(params.data(), r0.data(), nullptr));
  EXPECT_EQ(r0, rn);
  return sum;
}

// A seeded linear congruential generator of our own: uniform in [lo, hi).
struct Lcg {
  std::uint64_t s;
  double operator()(double lo, double hi) {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(s >> 11) * 0x1.0p-53;
  }
};

std::vector<double> pose(Lcg& g, double spread) { return {g(-spread, spread), g(-spread, spread), g(-3.1, 3.1)}; }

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

TEST(TebTermGradients, InflatedObstacle) {
  // d = 0.5: both hinges active (0.55 and 0.6).
  check<tt::InflatedObstacleTerm, 2, 3>({7.07, 1.0, 0.5, 0.5, 0.05, 0.316, 0.6}, {{1.3, 0.9, 0.4}});
}

// TEB's smooth sign: fast_sigmoid(100 proj) = 100 proj / (1 + |100 proj|).
TEST(TebSmoothSign, ValuesAndTheSegmentVelocity) {
  EXPECT_DOUBLE_EQ(tt::smooth_sign(0.01), 0.5);
  EXPECT_DOUBLE_EQ(tt::smooth_sign(-0.03), -0.75);
  EXPECT_DOUBLE_EQ(tt::smooth_sign(0.0), 0.0);
  // 5 mm forward along the heading in 0.5 s: |v| = 0.01 m/s, times 0.5 / 1.5.
  const double a[3] = {1.0, 2.0, 0.0}, b[3] = {1.005, 2.0, 0.3}, dt[1] = {0.5};
  double v = 0, w = 0;
  tt::segment_velocity(a, b, dt, &v, &w, true);
  EXPECT_NEAR(v, std::sqrt(0.005 * 0.005 + 1e-12) / 0.5 / 3.0, 1e-15);
  EXPECT_NEAR(w, 0.6, 1e-15);
  tt::segment_velocity(a, b, dt, &v, &w, false);  // the hard sign: the full speed
  EXPECT_NEAR(v, std::sqrt(0.005 * 0.005 + 1e-12) / 0.5, 1e-15);
  // Backwards 5 mm: the mirror value.
  const double c[3] = {0.995, 2.0, 0.0};
  tt::segment_velocity(a, c, dt, &v, &w, true);
  EXPECT_NEAR(v, -std::sqrt(0.005 * 0.005 + 1e-12) / 0.5 / 3.0, 1e-15);
}

TEST(TebTermGradients, SmoothSignVelocityAndAccelerations) {
  // Short segments (|100 proj| about 0.3-2), where the sigmoid's slope and its yaw
  // dependence matter; tight bounds so the hinges are active.
  tt::VelocityTerm v{3.16, 1.0, 0.002, 0.002, 0.01, 0.0005};
  v.smooth_sign = true;
  check<tt::VelocityTerm, 2, 3, 3, 1>(v, {{0.0, 0.0, 0.2}, {0.004, -0.003, 0.5}, {0.3}});
  check<tt::VelocityTerm, 2, 3, 3, 1>(v, {{0.0, 0.0, 0.2}, {-0.01, 0.004, 0.1}, {0.25}});
  tt::AccelerationTerm ac{3.16, 1.0, 0.005, 0.01, 0.0005};
  ac.smooth_sign = true;
  check<tt::AccelerationTerm, 2, 3, 3, 3, 1, 1>(ac, {{0, 0, 0.1}, {0.004, 0.001, 0.2}, {0.02, 0.003, 0.4}, {0.3}, {0.28}});
  tt::BoundaryAccelerationTerm ba{3.16, 1.0, 0.005, 0.01, 0.0005, 0.001, 0.0, true};
  ba.smooth_sign = true;
  check<tt::BoundaryAccelerationTerm, 2, 3, 3, 1>(ba, {{0, 0, 0.1}, {0.006, 0.002, 0.3}, {0.3}});
}

TEST(TebTermGradients, ViaPoint) { check<tt::ViaPointTerm, 2, 3>({1.0, 2.0, -1.0}, {{1.5, -0.7, 0.1}}); }

TEST(TebTermGradients, Capsize) {
  check<capbench::CapsizeTerm, 2, 3>({10.0, 1.2, 0.0}, {{0.0, 0.0, 0.3}});
  // Across the +-pi seam the wrapped difference keeps a unit slope.
  check<capbench::CapsizeTerm, 2, 3>({10.0, 3.0, 10.0}, {{0.0, 0.0, -3.0}});
}

namespace ta = teb_terms::analytic;

TEST(TebAnalyticJacobians, AtTheAutodiffCheckPoints) {
  EXPECT_GT((check_analytic<tt::TimeTerm, ta::TimeCost, 1, 1>({1.3}, {{0.37}})), 0.0);
  EXPECT_GT((check_analytic<tt::KinematicsTerm, ta::KinematicsCost, 2, 3, 3>(
                {31.6, 1.0}, {{0.1, 0.2, 0.3}, {-0.2, 0.35, 0.9}})),
            0.0);
  const tt::VelocityTerm v{3.16, 1.0, 0.8, 0.2, 1.0, 0.05};
  EXPECT_GT((check_analytic<tt::VelocityTerm, ta::VelocityCost, 2, 3, 3, 1>(
                v, {{0.0, 0.0, 0.2}, {0.4, 0.15, 0.9}, {0.3}})),
            0.0);
  EXPECT_GT((check_analytic<tt::VelocityTerm, ta::VelocityCost, 2, 3, 3, 1>(
                v, {{0.0, 0.0, 0.2}, {-0.3, -0.05, -0.6}, {0.25}})),
            0.0);
  EXPECT_GT((check_analytic<tt::AccelerationTerm, ta::AccelerationCost, 2, 3, 3, 3, 1, 1>(
                {3.16, 1.0, 0.5, 1.0, 0.05}, {{0, 0, 0.1}, {0.1, 0.01, 0.2}, {0.45, 0.1, 0.8}, {0.3}, {0.28}})),
            0.0);
  for (bool from : {true, false})
    EXPECT_GT((check_analytic<tt::BoundaryAccelerationTerm, ta::BoundaryAccelerationCost, 2, 3, 3, 1>(
                  {3.16, 1.0, 0.5, 1.0, 0.05, from ? 0.1 : 0.0, 0.0, from}, {{0, 0, 0.1}, {0.3, 0.05, 0.7}, {0.3}})),
              0.0);
  EXPECT_GT((check_analytic<tt::ObstacleTerm, ta::ObstacleCost, 1, 3>({7.07, 1.0, 0.5, 0.5, 0.05}, {{1.2, 0.8, 0.4}})),
            0.0);
  EXPECT_GT((check_analytic<tt::InflatedObstacleTerm, ta::InflatedObstacleCost, 2, 3>(
                {7.07, 1.0, 0.5, 0.5, 0.05, 0.316, 0.6}, {{1.3, 0.9, 0.4}})),
            0.0);
  EXPECT_GT((check_analytic<tt::ViaPointTerm, ta::ViaPointCost, 2, 3>({1.0, 2.0, -1.0}, {{1.5, -0.7, 0.1}})), 0.0);
  // The smooth sign (the yaw of the first pose now moves v).
  tt::VelocityTerm vs{3.16, 1.0, 0.002, 0.002, 0.01, 0.0005};
  vs.smooth_sign = true;
  EXPECT_GT((check_analytic<tt::VelocityTerm, ta::VelocityCost, 2, 3, 3, 1>(
                vs, {{0.0, 0.0, 0.2}, {0.004, -0.003, 0.5}, {0.3}})),
            0.0);
  tt::AccelerationTerm as{3.16, 1.0, 0.005, 0.01, 0.0005};
  as.smooth_sign = true;
  EXPECT_GT((check_analytic<tt::AccelerationTerm, ta::AccelerationCost, 2, 3, 3, 3, 1, 1>(
                as, {{0, 0, 0.1}, {0.004, 0.001, 0.2}, {0.02, 0.003, 0.4}, {0.3}, {0.28}})),
            0.0);
  for (bool from : {true, false}) {
    tt::BoundaryAccelerationTerm bs{3.16, 1.0, 0.005, 0.01, 0.0005, from ? 0.001 : 0.0, 0.0, from};
    bs.smooth_sign = true;
    EXPECT_GT((check_analytic<tt::BoundaryAccelerationTerm, ta::BoundaryAccelerationCost, 2, 3, 3, 1>(
                  bs, {{0, 0, 0.1}, {0.006, 0.002, 0.3}, {0.3}})),
              0.0);
  }
  EXPECT_GT((check_analytic<capbench::CapsizeTerm, capbench::CapsizeCost, 2, 3>({10.0, 1.2, 0.0}, {{0.0, 0.0, 0.3}})), 0.0);
  EXPECT_GT((check_analytic<capbench::CapsizeTerm, capbench::CapsizeCost, 2, 3>({10.0, 3.0, 10.0}, {{0.0, 0.0, -3.0}})), 0.0);
}

// Seeded random points: segments of up to ~0.6 m in any direction (so forward and
// backward motion, active and inactive hinges), gaps 0.05-0.6 s.
TEST(TebAnalyticJacobians, AtSeededRandomPoints) {
  Lcg g{20261214};  // (seed 12345 drew a velocity exactly at the omega hinge's kink)
  int active_v = 0, active_a = 0, active_o = 0, back = 0;
  for (int it = 0; it < 200; ++it) {
    const auto a = pose(g, 0.3), b = pose(g, 0.3), c = pose(g, 0.3);
    const double dt1 = g(0.05, 0.6), dt2 = g(0.05, 0.6);
    const tt::KinematicsTerm k{31.6, g(0.5, 2.0)};
    check_analytic<tt::KinematicsTerm, ta::KinematicsCost, 2, 3, 3>(k, {a, b});
    const tt::VelocityTerm v{3.16, 1.0, 0.8, 0.2, 1.0, 0.05};
    const double sv = check_analytic<tt::VelocityTerm, ta::VelocityCost, 2, 3, 3, 1>(v, {a, b, {dt1}});
    const tt::AccelerationTerm ac{3.16, 1.0, 0.5, 1.0, 0.05};
    const double sa =
        check_analytic<tt::AccelerationTerm, ta::AccelerationCost, 2, 3, 3, 3, 1, 1>(ac, {a, b, c, {dt1}, {dt2}});
    const tt::BoundaryAccelerationTerm ba{3.16, 1.0, 0.5, 1.0, 0.05, g(-0.2, 0.8), g(-1, 1), it % 2 == 0};
    check_analytic<tt::BoundaryAccelerationTerm, ta::BoundaryAccelerationCost, 2, 3, 3, 1>(ba, {a, b, {dt1}});
    const tt::ObstacleTerm ob{7.07, g(-0.3, 0.3), g(-0.3, 0.3), 0.5, 0.05};
    const double so = check_analytic<tt::ObstacleTerm, ta::ObstacleCost, 1, 3>(ob, {a});
    check_analytic<tt::InflatedObstacleTerm, ta::InflatedObstacleCost, 2, 3>(
        {7.07, ob.ox, ob.oy, 0.5, 0.05, 0.316, 0.6}, {a});
    // The smooth sign at a short segment from a (random direction, up to 3 cm).
    const std::vector<double> bs{a[0] + g(-0.03, 0.03), a[1] + g(-0.03, 0.03), g(-3.1, 3.1)};
    const std::vector<double> cs{bs[0] + g(-0.03, 0.03), bs[1] + g(-0.03, 0.03), g(-3.1, 3.1)};
    tt::VelocityTerm vsm{3.16, 1.0, 1e-6, 1e-6, 1.0, 1e-7};
    vsm.smooth_sign = true;
    check_analytic<tt::VelocityTerm, ta::VelocityCost, 2, 3, 3, 1>(vsm, {a, bs, {dt1}});
    tt::AccelerationTerm asm_{3.16, 1.0, 1e-6, 1.0, 1e-7};
    asm_.smooth_sign = true;
    check_analytic<tt::AccelerationTerm, ta::AccelerationCost, 2, 3, 3, 3, 1, 1>(asm_, {a, bs, cs, {dt1}, {dt2}});
    tt::BoundaryAccelerationTerm bsm{3.16, 1.0, 1e-6, 1.0, 1e-7, g(-0.05, 0.05), g(-1, 1), it % 2 == 0};
    bsm.smooth_sign = true;
    check_analytic<tt::BoundaryAccelerationTerm, ta::BoundaryAccelerationCost, 2, 3, 3, 1>(bsm, {a, bs, {dt1}});
    check_analytic<tt::ViaPointTerm, ta::ViaPointCost, 2, 3>({1.0, g(-1, 1), g(-1, 1)}, {a});
    check_analytic<capbench::CapsizeTerm, capbench::CapsizeCost, 2, 3>({10.0, g(-3.1, 3.1), it % 3 == 0 ? 10.0 : 0.0}, {a});
    check_analytic<tt::TimeTerm, ta::TimeCost, 1, 1>({g(0.5, 2.0)}, {{dt1}});
    active_v += sv > 0.0, active_a += sa > 0.0, active_o += so > 0.0;
    back += (b[0] - a[0]) * std::cos(a[2]) + (b[1] - a[1]) * std::sin(a[2]) < 0.0;
  }
  // The sample covers both sides of the hinges and both directions of motion.
  EXPECT_GT(active_v, 20);
  EXPECT_GT(active_a, 20);
  EXPECT_GT(active_o, 20);
  EXPECT_LT(active_o, 200);
  EXPECT_GT(back, 20);
  EXPECT_LT(back, 180);
}

// The shared segment velocities and headings' cos and sin: terms that read them give bit
// for bit what terms that compute them give, also after a parameter of the segment
// changes (the entry must be recomputed, not reused).
TEST(SegmentVelocities, SharedTermsMatchUnsharedBitForBitAndFollowParameterChanges) {
  Lcg g{7};
  std::vector<double> a = pose(g, 0.3), b = pose(g, 0.3), c = pose(g, 0.3), dt1{0.3}, dt2{0.25};
  ta::SegmentVelocities cache;
  cache.resize(2);
  // Tight bounds: every hinge active, so every parameter shows in the residuals.
  const tt::VelocityTerm vt{3.16, 1.0, 0.01, 0.01, 0.01, 0.001};
  const tt::AccelerationTerm at{3.16, 1.0, 0.001, 0.001, 0.0001};
  const ta::VelocityCost v_shared(vt, {&cache, 1}), v_own(vt);
  const ta::AccelerationCost a_shared(at, {&cache, 0}), a_own(at);
  // The kinematics terms of both segments read the poses' shared cos and sin (pose b's
  // is also segment 1's start, which the velocity term fills).
  const tt::KinematicsTerm kt{31.6, 1.0};
  const ta::KinematicsCost k0_shared(kt, {&cache, 0}), k1_shared(kt, {&cache, 1}), k_own(kt);
  const auto eval = [](const ceres::CostFunction& f, std::vector<const double*> p, int nj) {
    std::vector<double> out(2 + 2 * 11, -1.0);
    std::vector<double*> j;
    const std::vector<int> sizes{3, 3, 3, 1, 1};
    std::size_t off = 2;
    for (int i = 0; i < nj; ++i) j.push_back(out.data() + off), off += 2 * static_cast<std::size_t>(sizes[i]);
    EXPECT_TRUE(f.Evaluate(p.data(), out.data(), j.data()));
    return out;
  };
  std::vector<double> last_a;
  for (int round = 0; round < 4; ++round) {
    // Segment 1 (b -> c) through the velocity term first, then through the acceleration
    // term, which also fills segment 0; then the other order after a change.
    const auto vs = eval(v_shared, {b.data(), c.data(), dt2.data()}, 3);
    const auto as = eval(a_shared, {a.data(), b.data(), c.data(), dt1.data(), dt2.data()}, 5);
    EXPECT_EQ(vs, eval(v_own, {b.data(), c.data(), dt2.data()}, 3)) << "round " << round;
    EXPECT_EQ(as, eval(a_own, {a.data(), b.data(), c.data(), dt1.data(), dt2.data()}, 5)) << "round " << round;
    EXPECT_EQ(eval(k1_shared, {b.data(), c.data()}, 2), eval(k_own, {b.data(), c.data()}, 2)) << "round " << round;
    EXPECT_EQ(eval(k0_shared, {a.data(), b.data()}, 2), eval(k_own, {a.data(), b.data()}, 2)) << "round " << round;
    EXPECT_NE(as, last_a) << "round " << round;  // the change showed (the check can fail)
    last_a = as;
    // Move parameters of each kind in turn: yaws, a position, a gap.
    if (round == 0) c[2] += 0.4;
    if (round == 1) b[0] += 0.05, dt2[0] = 0.4;
    if (round == 2) a[2] -= 0.3;
  }
}

}  // namespace
}  // namespace capbench
