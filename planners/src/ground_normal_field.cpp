#include "capbench/planners/ground_normal_field.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "capbench/worlds/error.hpp"

namespace capbench {

namespace {

// Cell offsets of the Kriging support, in cell units; index k = (dj + 1) * 3 + (di + 1).
constexpr int kOff[9][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {0, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};

Eigen::Vector3d upward(Eigen::Vector3d n) {
  // As n.normalize() after the check, with the squared norm computed once.
  const double sq = n.squaredNorm();
  if (!(sq > 0.0)) return Eigen::Vector3d::UnitZ();
  n /= std::sqrt(sq);
  if (n.z() < 0.0) n = -n;
  // A vertical fit (a wall) would make the tilt undefined; keep it just below 90 deg.
  if (n.z() < 1e-3) {
    n.z() = 1e-3;
    n.normalize();
  }
  return n;
}

}  // namespace

void GroundNormalFieldConfig::fields(settings::Visitor& v) {
  v.number("variogram_range_cells", variogram_range_cells,
           settings::above("cells", 0, 1000, "range of the Gaussian variogram of the Kriged normal field"));
  v.integer("fit_radius", fit_radius, settings::closed("samples", 1, 5, "radius of the per-cell plane fit (1: 3x3)"));
}

void GroundNormalFieldConfig::validate() const { settings::validate(settings::of(*this), "<config>", "cap."); }

double GroundNormalField::gamma(double d) const {
  const double u = d / cfg_.variogram_range_cells;
  return 1.0 - std::exp(-u * u);
}

GroundNormalField::GroundNormalField(const TerrainMap& map, const GroundNormalFieldConfig& config)
    : g_(map.geometry()), cfg_(config) {
  cfg_.validate();
  if (g_.nx < 3 || g_.ny < 3) throw InputError("<map>", "heights", "the local map needs at least 3 x 3 samples");
  const Heightfield& hf = map.heightfield();
  const std::size_t n = static_cast<std::size_t>(g_.nx) * g_.ny;
  cz_.resize(n);
  for (int j = 0; j < g_.ny; ++j)
    for (int i = 0; i < g_.nx; ++i) cz_[idx(i, j)] = hf.at(i, j);
  // The plane fits are made when a query first needs a cell (a plan touches a few
  // hundred of an 8 x 8 m map's 6400 cells); each cell's fit is the same whenever it is made.
  cn_.resize(n);
  fitted_.assign(n, 0);
  // Ordinary Kriging matrix of the 9 support cells plus the Lagrange row; it depends
  // only on the grid geometry (in cell units, not even on the resolution).
  Eigen::Matrix<double, 10, 10> K = Eigen::Matrix<double, 10, 10>::Zero();
  for (int a = 0; a < 9; ++a) {
    for (int b = 0; b < 9; ++b) K(a, b) = gamma(std::hypot(kOff[a][0] - kOff[b][0], kOff[a][1] - kOff[b][1]));
    K(a, 9) = K(9, a) = 1.0;
  }
  kinv_ = K.fullPivLu().inverse();
  inv_range2_ = 1.0 / (cfg_.variogram_range_cells * cfg_.variogram_range_cells);
}

const Eigen::Vector3d& GroundNormalField::normal_of(int i, int j) const {
  const std::size_t c = idx(i, j);
  if (fitted_[c]) return cn_[c];
  const int rad = cfg_.fit_radius;
  const double r = g_.resolution;
  const int i0 = std::max(0, i - rad), i1 = std::min(g_.nx - 1, i + rad);
  const int j0 = std::max(0, j - rad), j1 = std::min(g_.ny - 1, j + rad);
  const double cnt = static_cast<double>((i1 - i0 + 1) * (j1 - j0 + 1));
  double mx = 0, my = 0, mz = 0;
  for (int jj = j0; jj <= j1; ++jj)
    for (int ii = i0; ii <= i1; ++ii) mx += ii, my += jj, mz += cz_[idx(ii, jj)];
  mx /= cnt, my /= cnt, mz /= cnt;
  double sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, szz = 0;
  for (int jj = j0; jj <= j1; ++jj) {
    for (int ii = i0; ii <= i1; ++ii) {
      const double dx = (ii - mx) * r, dy = (jj - my) * r, dz = cz_[idx(ii, jj)] - mz;
      sxx += dx * dx, syy += dy * dy, sxy += dx * dy, sxz += dx * dz, syz += dy * dz, szz += dz * dz;
    }
  }
  Eigen::Vector3d nrm;
  if (std::abs(sxy) <= 1e-12 * sxx && std::abs(sxx - syy) <= 1e-12 * sxx) {
    // Full symmetric window: the scatter matrix is [[A,0,p],[0,A,q],[p,q,c]] and the
    // eigenvector of its smallest eigenvalue (the plane normal of the total least
    // squares / SVD fit) is (-p, -q, A - lambda_min) in closed form, exact on planes.
    const double A = sxx, D = A - szz, pq = sxz * sxz + syz * syz;
    const double S = std::sqrt(D * D + 4.0 * pq);
    const double a_minus_l = D >= 0.0 ? 0.5 * (D + S) : (S - D > 0.0 ? 2.0 * pq / (S - D) : 0.0);
    nrm = Eigen::Vector3d(-sxz, -syz, a_minus_l);
  } else {
    Eigen::Matrix3d C;
    C << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    nrm = es.eigenvectors().col(0);
  }
  cn_[c] = upward(nrm);
  fitted_[c] = 1;
  return cn_[c];
}

GroundNormalField::Axis GroundNormalField::axis_x(double x) const { return axis(x, g_.origin_x, g_.nx); }
GroundNormalField::Axis GroundNormalField::axis_y(double y) const { return axis(y, g_.origin_y, g_.ny); }

GroundNormalField::Axis GroundNormalField::axis(double v, double origin, int n) const {
  // As GridGeometry's x_max, nearest_i and x_of compute them (y alike).
  const double vc = std::clamp(v, origin, origin + (n - 1) * g_.resolution);
  Axis a;
  a.dq = vc == v ? 1.0 / g_.resolution : 0.0;
  v = vc;
  a.c = std::clamp(GridGeometry::round_index((v - origin) / g_.resolution), 1, n - 2);
  a.q = (v - (origin + a.c * g_.resolution)) / g_.resolution;
  // The Gaussian variogram separates: 1 - exp(-(dx^2 + dy^2) / R^2) = 1 - ex(dx) ey(dy),
  // so the 9 right-hand sides need 3 + 3 exponentials (and no square roots).
  for (int k = 0; k < 3; ++k) {
    const double u = a.q - (k - 1);
    a.e[k] = std::exp(-u * u * inv_range2_);
  }
  return a;
}

void GroundNormalField::weights(const Axis& ax, const Axis& ay, double lambda[9]) const {
  // lambda = K^-1 (rhs, 1); the Lagrange multiplier (row 9) is not needed. Column by
  // column (K^-1 is column-major), so that the 9 rows accumulate side by side in
  // vector registers; each row's sum keeps the order
  // kinv(a, 9) + kinv(a, 0) rhs[0] + ... + kinv(a, 8) rhs[8], rhs[k] = 1 - ex ey at kOff[k].
  Eigen::Matrix<double, 9, 1> l = kinv_.col(9).head<9>();
  for (int bj = 0; bj < 3; ++bj)
    for (int bi = 0; bi < 3; ++bi) l += kinv_.col(3 * bj + bi).head<9>() * (1.0 - ax.e[bi] * ay.e[bj]);
  for (int a = 0; a < 9; ++a) lambda[a] = l[a];
}

void GroundNormalField::weight_gradients(const Axis& ax, const Axis& ay, double lx[9], double ly[9]) const {
  // d rhs[k] / d x = -(d ex[bi] / d q) ey[bj] dq/dx with d e / d q = -2 u e / R^2, u the
  // offset to the support column (as axis() takes it); y alike. The constant column
  // (the Lagrange row's 1) drops out.
  double dex[3], dey[3];
  for (int k = 0; k < 3; ++k) {
    dex[k] = -2.0 * (ax.q - (k - 1)) * inv_range2_ * ax.e[k] * ax.dq;
    dey[k] = -2.0 * (ay.q - (k - 1)) * inv_range2_ * ay.e[k] * ay.dq;
  }
  Eigen::Matrix<double, 9, 1> gx = Eigen::Matrix<double, 9, 1>::Zero(), gy = gx;
  for (int bj = 0; bj < 3; ++bj) {
    for (int bi = 0; bi < 3; ++bi) {
      const auto col = kinv_.col(3 * bj + bi).head<9>();
      gx -= col * (dex[bi] * ay.e[bj]);
      gy -= col * (ax.e[bi] * dey[bj]);
    }
  }
  for (int a = 0; a < 9; ++a) lx[a] = gx[a], ly[a] = gy[a];
}

GroundNormalField::NormalGradient GroundNormalField::normal_gradient(double x, double y) const {
  const Axis ax = axis_x(x), ay = axis_y(y);
  double lambda[9], lx[9], ly[9];
  weights(ax, ay, lambda);
  weight_gradients(ax, ay, lx, ly);
  // The sum m as normal_at(ax, ay) forms it, with its two derivatives beside it.
  Eigen::Vector3d m = Eigen::Vector3d::Zero(), mx = m, my = m;
  for (int k = 0; k < 9; ++k) {
    const Eigen::Vector3d& nk = normal_of(ax.c + kOff[k][0], ay.c + kOff[k][1]);
    m += lambda[k] * nk;
    mx += lx[k] * nk;
    my += ly[k] * nk;
  }
  NormalGradient g;
  g.n = upward(m);
  const double len = m.norm();
  // Not differentiable where upward() substituted or clamped: a zero sum or a wall.
  if (!(len > 0.0) || std::abs(m.z()) < 1e-3 * len) return g;
  // d (m / |m|) = (dm - u (u . dm)) / |m| with u = m / |m|; upward() may have flipped the sign.
  const Eigen::Vector3d u = m / len;
  const double sign = m.z() < 0.0 ? -1.0 : 1.0;
  g.dx = sign * (mx - u * u.dot(mx)) / len;
  g.dy = sign * (my - u * u.dot(my)) / len;
  return g;
}

GroundNormalField::Sample GroundNormalField::at(double x, double y) const {
  const Axis ax = axis_x(x), ay = axis_y(y);
  const int ic = ax.c, jc = ay.c;
  double lambda[9];
  weights(ax, ay, lambda);
  const double r = g_.resolution;
  // Heights are Kriged as residuals to the centre cell's fitted plane: ordinary
  // Kriging reproduces only constants, and this detrending makes planes exact too
  // (which the SE(3) mapping needs: it fits a plane to heights at the wheels).
  const Eigen::Vector3d& nc = normal_of(ic, jc);
  const double gx = -nc.x() / nc.z() * r, gy = -nc.y() / nc.z() * r;  // height change per cell
  const double zc = cz_[idx(ic, jc)];
  Sample s;
  double dz = 0.0;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int k = 0; k < 9; ++k) {
    const int i = ic + kOff[k][0], j = jc + kOff[k][1];
    dz += lambda[k] * (cz_[idx(i, j)] - zc - gx * kOff[k][0] - gy * kOff[k][1]);
    n += lambda[k] * normal_of(i, j);
  }
  s.z = zc + gx * ax.q + gy * ay.q + dz;
  s.normal = upward(n);
  return s;
}

Eigen::Vector3d GroundNormalField::normal_at(double x, double y) const { return normal_at(axis_x(x), axis_y(y)); }

Eigen::Vector3d GroundNormalField::normal_at(const Axis& ax, const Axis& ay) const {
  double lambda[9];
  weights(ax, ay, lambda);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int k = 0; k < 9; ++k) n += lambda[k] * normal_of(ax.c + kOff[k][0], ay.c + kOff[k][1]);
  return upward(n);
}

}  // namespace capbench
