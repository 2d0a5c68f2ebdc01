#include "capbench/planners/dense_qp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

namespace capbench {

DenseQpResult solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                             const Eigen::VectorXd& d, const Eigen::VectorXd& x0, int max_iterations,
                             const std::vector<int>& initial_active) {
  const Eigen::Index n = H.rows(), m = C.rows();
  DenseQpResult out;
  out.x = x0;
  out.lambda = Eigen::VectorXd::Zero(m);
  const Eigen::LLT<Eigen::MatrixXd> llt(H);
  if (llt.info() != Eigen::Success || n == 0) return out;

  Eigen::VectorXd& x = out.x;
  std::vector<int>& work = out.active;  // in the order the rows joined
  // The warm working set: rows active at x0, each kept only if it is independent of
  // those kept before it (its component orthogonal to them, in H^-1's metric, is not
  // negligible), so that A H^-1 A' stays positive definite.
  {
    Eigen::MatrixXd basis(n, 0);  // L^-1 a for the kept rows, orthonormalised
    for (int i : initial_active) {
      if (i < 0 || i >= m || std::find(work.begin(), work.end(), i) != work.end()) continue;
      if (std::abs(d(i) - C.row(i).dot(x)) > 1e-12 * (1.0 + std::abs(d(i)))) continue;
      Eigen::VectorXd y = llt.matrixL().solve(C.row(i).transpose());
      const double norm0 = y.norm();
      for (Eigen::Index c = 0; c < basis.cols(); ++c) y -= basis.col(c).dot(y) * basis.col(c);
      if (!(y.norm() > 1e-9 * norm0)) continue;
      basis.conservativeResize(n, basis.cols() + 1);
      basis.col(basis.cols() - 1) = y / y.norm();
      work.push_back(i);
    }
  }
  Eigen::VectorXd lam;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    // The equality-constrained step on the working set A = C_W, range-space form:
    //   p = -H^-1 (q + A' lam),  (A H^-1 A') lam = -A H^-1 q,  q = H x + g.
    const Eigen::VectorXd q = H * x + g;
    const Eigen::VectorXd hq = llt.solve(q);
    Eigen::VectorXd p;
    const auto k = static_cast<Eigen::Index>(work.size());
    if (k == 0) {
      lam.resize(0);
      p = -hq;
    } else {
      Eigen::MatrixXd A(k, n);
      for (Eigen::Index r = 0; r < k; ++r) A.row(r) = C.row(work[static_cast<std::size_t>(r)]);
      const Eigen::MatrixXd ha = llt.solve(A.transpose());  // n x k
      const Eigen::MatrixXd S = A * ha;
      lam = S.ldlt().solve(-(A * hq));
      p = -(hq + ha * lam);
    }
    const double scale = 1.0 + x.lpNorm<Eigen::Infinity>();
    if (p.lpNorm<Eigen::Infinity>() <= 1e-12 * scale) {
      // Stationary on the working set: optimal when every multiplier is >= 0, else the
      // most negative one's row leaves (the first such row on a tie).
      Eigen::Index worst = -1;
      double most = -1e-12 * (1.0 + (lam.size() ? lam.lpNorm<Eigen::Infinity>() : 0.0));
      for (Eigen::Index r = 0; r < k; ++r)
        if (lam(r) < most) most = lam(r), worst = r;
      if (worst < 0) {
        out.converged = true;
        break;
      }
      work.erase(work.begin() + worst);
      continue;
    }
    // The longest step along p that keeps every row outside the working set feasible;
    // the first row to block joins it.
    double alpha = 1.0;
    int block = -1;
    const double pn = p.lpNorm<Eigen::Infinity>();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (std::find(work.begin(), work.end(), static_cast<int>(i)) != work.end()) continue;
      const double ap = C.row(i).dot(p);
      if (ap <= 1e-14 * pn * (1.0 + C.row(i).lpNorm<Eigen::Infinity>())) continue;
      const double slack = std::max(0.0, d(i) - C.row(i).dot(x));
      const double t = slack / ap;
      if (t < alpha) alpha = t, block = static_cast<int>(i);
    }
    x += alpha * p;
    if (block >= 0) work.push_back(block);
  }
  for (std::size_t r = 0; r < work.size() && static_cast<Eigen::Index>(r) < lam.size(); ++r)
    out.lambda(work[r]) = lam(static_cast<Eigen::Index>(r));
  out.objective = 0.5 * x.dot(H * x) + g.dot(x);
  return out;
}

}  // namespace capbench
