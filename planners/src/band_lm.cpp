#include "capbench/planners/band_lm.hpp"

#include <ceres/cost_function.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace capbench {

BandLm::BandLm() = default;
BandLm::~BandLm() = default;

void BandLm::add_block(double* p, int size) {
  if (size < 1 || size > kMaxBlockSize) throw std::invalid_argument("BandLm: block size must be 1..4");
  if (block_of_.count(p)) throw std::invalid_argument("BandLm: block registered twice");
  Block b{p, size, {}, {}, {}};
  for (int e = 0; e < kMaxBlockSize; ++e) {
    b.fixed[e] = false;
    b.lower[e] = -std::numeric_limits<double>::infinity();
    b.var[e] = -1;
  }
  block_of_.emplace(p, static_cast<int>(blocks_.size()));
  blocks_.push_back(b);
}

void BandLm::set_constant(double* p, int element) {
  const auto it = block_of_.find(p);
  if (it == block_of_.end()) throw std::invalid_argument("BandLm: unknown block");
  Block& b = blocks_[static_cast<std::size_t>(it->second)];
  for (int e = 0; e < b.size; ++e)
    if (element < 0 || e == element) b.fixed[e] = true;
}

void BandLm::set_lower_bound(double* p, int element, double lower) {
  const auto it = block_of_.find(p);
  if (it == block_of_.end() || element < 0 || element >= blocks_[static_cast<std::size_t>(it->second)].size)
    throw std::invalid_argument("BandLm: unknown block or element");
  blocks_[static_cast<std::size_t>(it->second)].lower[element] = lower;
}

void BandLm::add(ceres::CostFunction* cost, std::initializer_list<double*> blocks) {
  Residual r;
  r.cost.reset(cost);
  const auto& sizes = cost->parameter_block_sizes();
  if (sizes.size() != blocks.size() || blocks.size() > static_cast<std::size_t>(kMaxBlocksPerResidual))
    throw std::invalid_argument("BandLm: parameter blocks do not match the cost function");
  std::size_t i = 0;
  for (double* p : blocks) {
    const auto it = block_of_.find(p);
    if (it == block_of_.end() || blocks_[static_cast<std::size_t>(it->second)].size != sizes[i])
      throw std::invalid_argument("BandLm: unknown parameter block or wrong size");
    if (std::find(r.blocks, r.blocks + r.num_blocks, it->second) != r.blocks + r.num_blocks)
      throw std::invalid_argument("BandLm: a parameter block appears twice in one residual");
    r.blocks[r.num_blocks++] = it->second;
    ++i;
  }
  r.num_residuals = cost->num_residuals();
  residuals_.push_back(std::move(r));
}

void BandLm::index_variables() {
  var_ptr_.clear();
  lower_.clear();
  for (Block& b : blocks_) {
    for (int e = 0; e < b.size; ++e) {
      b.var[e] = b.fixed[e] ? -1 : static_cast<int>(var_ptr_.size());
      if (b.fixed[e]) continue;
      var_ptr_.push_back(b.p + e);
      lower_.push_back(b.lower[e]);
    }
  }
}

void BandLm::build_pattern() {
  const int n = num_free_variables();
  std::size_t max_r = 1, max_j = 1;
  bw_ = 0;
  locals_.clear();
  vars_.clear();
  for (Residual& r : residuals_) {
    r.var_off = vars_.size();
    std::size_t jsize = 0;
    for (int s = 0; s < r.num_blocks; ++s) {
      const Block& b = blocks_[static_cast<std::size_t>(r.blocks[s])];
      jsize += static_cast<std::size_t>(b.size * r.num_residuals);
      for (int e = 0; e < b.size; ++e) {
        if (b.var[e] < 0) continue;
        locals_.push_back(s * kMaxBlockSize + e);
        vars_.push_back(b.var[e]);
      }
    }
    r.num_vars = vars_.size() - r.var_off;
    max_r = std::max(max_r, static_cast<std::size_t>(r.num_residuals));
    max_j = std::max(max_j, jsize);
    if (r.num_vars > 0) {
      const auto first = vars_.begin() + static_cast<std::ptrdiff_t>(r.var_off);
      const auto [lo, hi] = std::minmax_element(first, first + static_cast<std::ptrdiff_t>(r.num_vars));
      bw_ = std::max(bw_, *hi - *lo);
    }
  }
  std::size_t jtotal = 0;
  slots_.clear();
  for (Residual& r : residuals_) {
    r.joff = jtotal;
    jtotal += r.num_vars * static_cast<std::size_t>(r.num_residuals);
    r.slot_off = slots_.size();
    const int* v = vars_.data() + r.var_off;
    for (std::size_t a = 0; a < r.num_vars; ++a)
      for (std::size_t c = 0; c <= a; ++c)
        slots_.push_back(static_cast<int>(slot(std::max(v[a], v[c]), std::min(v[a], v[c]))));
  }
  h_.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(bw_ + 1), 0.0);
  jstore_.assign(jtotal, 0.0);
  rbuf_.assign(max_r, 0.0);
  jbuf_.assign(max_j, 0.0);
  g_.setZero(n);
}

bool BandLm::band_cholesky(int n, int bw, std::vector<double>* a) {
  double* A = a->data();
  const int w = bw + 1;
  for (int i = 0; i < n; ++i) {
    const int k0 = std::max(0, i - bw);
    double* Li = A + static_cast<std::ptrdiff_t>(i) * w - i + bw;  // Li[j] = L(i, j)
    for (int j = k0; j <= i; ++j) {
      const double* Lj = A + static_cast<std::ptrdiff_t>(j) * w - j + bw;
      double s = Li[j];
      for (int k = k0; k < j; ++k) s -= Li[k] * Lj[k];
      if (j < i) {
        Li[j] = s / Lj[j];
      } else {
        if (!(s > 0.0) || !std::isfinite(s)) return false;
        Li[i] = std::sqrt(s);
      }
    }
  }
  return true;
}

void BandLm::band_solve(int n, int bw, const std::vector<double>& l, Eigen::VectorXd* b) {
  const double* L = l.data();
  const int w = bw + 1;
  Eigen::VectorXd& x = *b;
  for (int i = 0; i < n; ++i) {  // L y = b
    const double* Li = L + static_cast<std::ptrdiff_t>(i) * w - i + bw;
    double s = x[i];
    for (int k = std::max(0, i - bw); k < i; ++k) s -= Li[k] * x[k];
    x[i] = s / Li[i];
  }
  for (int i = n - 1; i >= 0; --i) {  // L^T x = y
    const double* Li = L + static_cast<std::ptrdiff_t>(i) * w - i + bw;
    x[i] /= Li[i];
    for (int k = std::max(0, i - bw); k < i; ++k) x[k] -= Li[k] * x[i];
  }
}

bool BandLm::evaluate(bool jacobians, double* cost, Eigen::VectorXd* grad) {
  double total = 0.0;
  Eigen::VectorXd& g = grad ? *grad : g_;
  if (jacobians) {
    if (!grad) std::fill(h_.begin(), h_.end(), 0.0);
    g.setZero(static_cast<Eigen::Index>(var_ptr_.size()));
  }
  const double* params[kMaxBlocksPerResidual];
  double* jac[kMaxBlocksPerResidual];
  int jstride[kMaxBlocksPerResidual];
  double local[64 * 4];  // J restricted to the free variables, column-major (m <= 4 rows)
  for (Residual& r : residuals_) {
    const int m = r.num_residuals;
    double* jp = jbuf_.data();
    for (int s = 0; s < r.num_blocks; ++s) {
      const Block& b = blocks_[static_cast<std::size_t>(r.blocks[s])];
      params[s] = b.p;
      bool any_free = false;
      for (int e = 0; e < b.size; ++e) any_free = any_free || b.var[e] >= 0;
      jac[s] = (jacobians && any_free) ? jp : nullptr;
      jstride[s] = b.size;
      jp += b.size * m;
    }
    if (!r.cost->Evaluate(params, rbuf_.data(), jacobians ? jac : nullptr)) return false;
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(rbuf_[static_cast<std::size_t>(i)])) return false;
      total += 0.5 * rbuf_[static_cast<std::size_t>(i)] * rbuf_[static_cast<std::size_t>(i)];
    }
    if (!jacobians) continue;
    const std::size_t q = r.num_vars;
    const int* locals = locals_.data() + r.var_off;
    const int* vars = vars_.data() + r.var_off;
    if (q * static_cast<std::size_t>(m) > sizeof(local) / sizeof(local[0]))
      throw std::logic_error("BandLm: residual block too large");
    // In gradient-only mode the restricted Jacobian is kept (jstore_), so that an
    // accepted line-search point gets its J^T J without evaluating again.
    double* const jl = grad ? jstore_.data() + r.joff : local;
    for (std::size_t a = 0; a < q; ++a) {
      const int s = locals[a] / kMaxBlockSize, e = locals[a] % kMaxBlockSize;
      double gsum = 0.0;
      for (int i = 0; i < m; ++i) {
        const double v = jac[s][i * jstride[s] + e];
        if (!std::isfinite(v)) return false;
        jl[a * static_cast<std::size_t>(m) + static_cast<std::size_t>(i)] = v;
        gsum += v * rbuf_[static_cast<std::size_t>(i)];
      }
      g[vars[a]] += gsum;
    }
    if (!grad) accumulate_h(r, local);
  }
  *cost = total;
  return std::isfinite(total);
}

void BandLm::accumulate_h(const Residual& r, const double* local) {
  const std::size_t q = r.num_vars, m = static_cast<std::size_t>(r.num_residuals);
  double* hv = h_.data();
  const int* slots = slots_.data() + r.slot_off;
  std::size_t k = 0;
  for (std::size_t a = 0; a < q; ++a) {
    const double* ja = local + a * m;
    for (std::size_t c = 0; c <= a; ++c, ++k) {
      const double* jc = local + c * m;
      double acc = 0.0;
      for (std::size_t i = 0; i < m; ++i) acc += ja[i] * jc[i];
      hv[slots[k]] += acc;
    }
  }
}

void BandLm::assemble_h_from_store() {
  std::fill(h_.begin(), h_.end(), 0.0);
  for (const Residual& r : residuals_) accumulate_h(r, jstore_.data() + r.joff);
}

void BandLm::read_x(Eigen::VectorXd* x) const {
  x->resize(static_cast<Eigen::Index>(var_ptr_.size()));
  for (std::size_t i = 0; i < var_ptr_.size(); ++i) (*x)[static_cast<Eigen::Index>(i)] = *var_ptr_[i];
}

void BandLm::write_x(const Eigen::VectorXd& x) {
  for (std::size_t i = 0; i < var_ptr_.size(); ++i) *var_ptr_[i] = x[static_cast<Eigen::Index>(i)];
}

double BandLm::model_decrease(const Eigen::VectorXd& s) const {
  // s.H.s over the band: diagonal once, off-diagonal entries twice.
  const int n = static_cast<int>(s.size());
  double shs = 0.0;
  for (int i = 0; i < n; ++i) {
    double off = 0.0;
    for (int j = std::max(0, i - bw_); j < i; ++j) off += h_[slot(i, j)] * s[j];
    shs += s[i] * (2.0 * off + h_[slot(i, i)] * s[i]);
  }
  return -(g_.dot(s) + 0.5 * shs);
}

namespace {

// The minimiser over [lo, hi] of the cubic through phi(0) = f0, phi'(0) = d0,
// phi(a) = fa, phi'(a) = da.
double cubic_step(double f0, double d0, double a, double fa, double da, double lo, double hi) {
  const double A = fa - f0 - d0 * a, B = da - d0;
  const double c3 = (B * a - 2.0 * A) / (a * a * a), c2 = (3.0 * A - B * a) / (a * a);
  const auto p = [&](double t) { return ((c3 * t + c2) * t + d0) * t; };
  double best = lo, pbest = p(lo);
  const auto consider = [&](double t) {
    if (!(t >= lo && t <= hi)) return;
    const double v = p(t);
    if (v < pbest) best = t, pbest = v;
  };
  consider(hi);
  const double qa = 3.0 * c3, qb = 2.0 * c2;  // p'(t) = qa t^2 + qb t + d0
  if (std::abs(qa) > 1e-300) {
    const double disc = qb * qb - 4.0 * qa * d0;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      consider((-qb + sq) / (2.0 * qa));
      consider((-qb - sq) / (2.0 * qa));
    }
  } else if (std::abs(qb) > 1e-300) {
    consider(-d0 / qb);
  }
  return best;
}

// The minimiser over [lo, hi] of the quadratic through phi(0) = f0, phi'(0) = d0 and
// phi(a) = fa.
double quadratic_step(double f0, double d0, double a, double fa, double lo, double hi) {
  const double c = (fa - f0 - d0 * a) / (a * a);
  const auto q = [&](double t) { return (c * t + d0) * t; };
  double best = q(lo) <= q(hi) ? lo : hi;
  if (c > 0.0) {
    const double t = -d0 / (2.0 * c);
    if (t >= lo && t <= hi && q(t) < q(best)) best = t;
  }
  return best;
}

}  // namespace

BandLmSummary BandLm::solve(const BandLmOptions& o) {
  BandLmSummary sum;
  index_variables();
  build_pattern();
  const int n = num_free_variables();
  double cost = 0.0;
  ++sum.evaluations;
  if (!evaluate(true, &cost)) {
    sum.ok = false;
    return sum;
  }
  sum.initial_cost = sum.final_cost = cost;
  if (n == 0) return sum;
  read_x(&x_);
  if (o.step_rule == LmStepRule::kG2o) {
    solve_g2o(o, cost, &sum);
    return sum;
  }
  double radius = o.initial_radius, decrease_factor = 2.0;
  Eigen::VectorXd step(n), x_try(n), g_try(n);
  const auto project = [&](double alpha, Eigen::VectorXd* out) {
    for (int v = 0; v < n; ++v) (*out)[v] = std::max(x_[v] + alpha * step[v], lower_[static_cast<std::size_t>(v)]);
  };
  for (int it = 0; it < o.max_iterations; ++it) {
    if (g_.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) break;
    chol_ = h_;
    for (int v = 0; v < n; ++v) chol_[slot(v, v)] += std::clamp(h_[slot(v, v)], 1e-6, 1e32) / radius;
    bool good = band_cholesky(n, bw_, &chol_);
    double model = 0.0;
    if (good) {
      step = -g_;
      band_solve(n, bw_, chol_, &step);
      model = model_decrease(step);
      good = step.allFinite() && model > 0.0;
    }
    if (!good) {
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      continue;
    }
    // Armijo backtracking along the step (projected onto the bounds), cubic
    // interpolation from the value and slope at both ends, contraction in [1e-3, 0.6]
    // (Ceres' defaults for the same search).
    const double d0 = g_.dot(step);
    const bool cubic = o.line_search == LmLineSearch::kCubic;
    double alpha = 1.0, fa = 0.0;
    bool valid = false, stored = false;  // stored: jstore_ and g_try hold J and g at x_try
    for (int ls = 0; ls < 20; ++ls) {
      project(alpha, &x_try);
      write_x(x_try);
      ++sum.evaluations;
      valid = cubic ? evaluate(true, &fa, &g_try) : evaluate(false, &fa);
      stored = valid && cubic;
      if (valid && fa <= cost + 1e-4 * alpha * d0) break;
      const double lo = 1e-3 * alpha, hi = 0.6 * alpha;
      if (!valid)
        alpha *= 0.5;
      else
        alpha = cubic ? cubic_step(cost, d0, alpha, fa, g_try.dot(step), lo, hi) : quadratic_step(cost, d0, alpha, fa, lo, hi);
      valid = false;
    }
    if (!valid) {  // the search failed: the full step, as Ceres keeps it
      alpha = 1.0;
      project(alpha, &x_try);
      write_x(x_try);
      ++sum.evaluations;
      valid = evaluate(false, &fa);
      stored = false;
    }
    const double rho = valid ? (cost - fa) / model : -1.0;
    const double change = (x_try - x_).norm();
    if (valid && change <= 1e-8 * (x_.norm() + 1e-8)) break;
    if (valid && std::abs(cost - fa) <= o.function_tolerance * cost) {
      if (fa < cost)
        x_ = x_try, cost = fa, sum.final_cost = fa;
      else
        write_x(x_);
      break;
    }
    if (valid && rho > o.min_relative_decrease) {
      x_ = x_try;
      cost = fa;
      sum.final_cost = cost;
      ++sum.iterations;
      radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)));
      decrease_factor = 2.0;
      if (it + 1 == o.max_iterations) break;
      if (stored && o.reuse_search_jacobians) {  // the J and g a fresh evaluation at x_try would give
        g_ = g_try;
        assemble_h_from_store();
      } else {
        ++sum.evaluations;
        if (!evaluate(true, &cost)) {
          sum.ok = false;
          return sum;
        }
      }
    } else {
      write_x(x_);
      radius /= decrease_factor;
      decrease_factor *= 2.0;
    }
  }
  write_x(x_);
  return sum;
}

void BandLm::solve_g2o(const BandLmOptions& o, double cost, BandLmSummary* sum) {
  const int n = num_free_variables();
  // g2o measures chi2 = sum e^T Omega e = 2 * cost.
  double lambda = 0.0;
  for (int v = 0; v < n; ++v) lambda = std::max(lambda, std::abs(h_[slot(v, v)]));
  lambda *= o.g2o_tau;
  double nu = 2.0;
  Eigen::VectorXd step(n), x_try(n);
  bool stop = false;
  for (int it = 0; it < o.max_iterations && !stop; ++it) {
    double rho = 0.0;
    int trials = 0;
    bool accepted = false;
    do {
      chol_ = h_;
      for (int v = 0; v < n; ++v) chol_[slot(v, v)] += lambda;
      bool solved = band_cholesky(n, bw_, &chol_);
      double chi2_new = std::numeric_limits<double>::max(), fa = 0.0;
      if (solved) {
        step = -g_;
        band_solve(n, bw_, chol_, &step);
        solved = step.allFinite();
      }
      if (solved) {
        for (int v = 0; v < n; ++v) x_try[v] = std::max(x_[v] + step[v], lower_[static_cast<std::size_t>(v)]);
        write_x(x_try);
        ++sum->evaluations;
        if (evaluate(false, &fa) && std::isfinite(fa)) chi2_new = 2.0 * fa;
      }
      // g2o's computeScale: delta . (lambda delta + b) with b = -J^T r, plus 1e-3.
      double scale = 1.0;
      if (solved) {
        scale = 1e-3;
        for (int v = 0; v < n; ++v) scale += step[v] * (lambda * step[v] - g_[v]);
      }
      rho = (2.0 * cost - chi2_new) / scale;
      ++trials;
      ++sum->trials;
      if (rho > 0.0 && chi2_new < std::numeric_limits<double>::max() && solved) {
        const double alpha = std::min(1.0 - std::pow(2.0 * rho - 1.0, 3), 2.0 / 3.0);
        lambda *= std::max(1.0 / 3.0, alpha);
        nu = 2.0;
        x_ = x_try;
        cost = fa;
        sum->final_cost = cost;
        ++sum->iterations;
        accepted = true;
      } else {
        lambda *= nu;
        nu *= 2.0;
        write_x(x_);
        if (!std::isfinite(lambda)) break;
      }
    } while (rho < 0.0 && trials < o.g2o_max_trials);
    // g2o's Terminate: every trial used (even if the last was accepted), no change, or
    // an infinite lambda.
    stop = trials == o.g2o_max_trials || rho == 0.0 || !std::isfinite(lambda);
    if (accepted && !stop && it + 1 < o.max_iterations) {
      ++sum->evaluations;
      if (!evaluate(true, &cost)) {
        sum->ok = false;
        break;
      }
    }
  }
  sum->lambda = lambda;
  write_x(x_);
}

}  // namespace capbench
