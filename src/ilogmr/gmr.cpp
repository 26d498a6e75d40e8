#include "ilogmr/gmr.hpp"

#include "ilogmr/kernels.hpp"
#include "ilogmr/options.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace ilogmr {

namespace {
// log(pi_k) + log N(x | mu_k[:dx], Sigma_k[:dx,:dx]) + dx/2 log(2 pi) for an active component k;
// leaves u = L_k^-1 (x - mu_k[:dx]), the whitened residual, for the caller.
double component_log_marginal(const Gmm& gmm, std::size_t k, const Eigen::Map<const Eigen::VectorXd>& xq, int dx,
                              VectorMax& u) {
  const MatrixMax& L = gmm.chol[k];
  u = xq - gmm.mean[k].head(dx);
  L.topLeftCorner(dx, dx).triangularView<Eigen::Lower>().solveInPlace(u);
  double hld = 0.0;
  for (int i = 0; i < dx; ++i) hld += std::log(L(i, i));
  return std::log(gmm.weight[k]) - hld - 0.5 * u.squaredNorm();
}
// Cov[y|x] = sum h_k (Cov_k + E_k E_k^T) - E E^T into cov (dy x dy, column-major), with
// Cov_k = L_yb L_yb^T + L_yy L_yy^T (the columns of L's y rows from dx on), E_k = mk[k], E = m.
void gmr_covariance(const Gmm& gmm, int dx, int dy, const std::array<double, kMaxComponents>& h,
                    const std::array<VectorMax, kMaxComponents>& mk, const Eigen::Map<Eigen::VectorXd>& m,
                    double* cov) {
  const int y0 = gmm.dim - dy;
  Eigen::Map<Eigen::MatrixXd> cv(cov, dy, dy);
  cv.setZero();
  for (int c = 0; c < gmm.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!(h[k] > 0.0)) continue;
    for (int j = 0; j < dy; ++j)
      for (int i = j; i < dy; ++i) {
        double a = 0.0;
        for (int t = dx; t <= y0 + j; ++t) a += gmm.chol[k](y0 + i, t) * gmm.chol[k](y0 + j, t);
        cv(i, j) += h[k] * (a + mk[k][i] * mk[k][j]);
      }
  }
  for (int j = 0; j < dy; ++j)
    for (int i = j; i < dy; ++i) {
      cv(i, j) -= m[i] * m[j];
      cv(j, i) = cv(i, j);
    }
}

}  // namespace

double chi_radius_95(int dof) {
  // sqrt(chi2.ppf(0.95, dof)) for dof = 1 .. kMaxStateDim (scipy.stats, 15 digits)
  static constexpr std::array<double, kMaxStateDim> kRadius{
      1.95996398454005, 2.44774683068082, 2.79548348291511, 3.08021574516805, 3.32723574360404, 3.54846265920102,
      3.7506186755441,  3.93793258650595, 4.11326848195209, 4.27867246389288, 4.43566653082516, 4.58541926299908,
      4.72885107556021, 4.86670230287826, 4.99957899624845, 5.12798475084162, 5.25234344252881, 5.37301585986796,
      5.49031212278921, 5.60450112358191, 5.71581781908043, 5.82446894329808, 5.93063753966705, 6.0344865980303,
      6.13616200352327, 6.23579495011102, 6.33350393300688, 6.42939640646207, 6.52357017317149, 6.6161145565764,
      6.70711139614999, 6.79663589728613};
  if (dof >= 1 && dof <= kMaxStateDim) return kRadius[static_cast<std::size_t>(dof - 1)];
  return std::numeric_limits<double>::quiet_NaN();
}

bool gmr_predict(const Gmm& gmm, int dx, int dy, const double* x, double* mean, double* cov, double offset_cap) {
  const int y0 = gmm.dim - dy;  // first output dimension
  if (!gmm.valid || dx < 1 || dy < 1 || dx > y0) return false;
  Eigen::Map<const Eigen::VectorXd> xq(x, dx);
  std::array<double, kMaxComponents> logh{};
  std::array<VectorMax, kMaxComponents> mk;
  double mx = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < gmm.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!gmm.active[k]) {
      logh[k] = -std::numeric_limits<double>::infinity();
      continue;
    }
    VectorMax u;
    logh[k] = component_log_marginal(gmm, k, xq, dx, u);
    const double un = u.norm();
    if (offset_cap > 0.0 && un > offset_cap) u *= offset_cap / un;  // no farther than its own data
    mk[k].noalias() = gmm.mean[k].tail(dy);
    mk[k].noalias() += gmm.chol[k].block(y0, 0, dy, dx) * u;
    if (logh[k] > mx) mx = logh[k];
  }
  if (!std::isfinite(mx)) return false;
  double s = 0.0;
  for (int c = 0; c < gmm.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    logh[k] = gmm.active[k] ? std::exp(logh[k] - mx) : 0.0;
    s += logh[k];
  }
  Eigen::Map<Eigen::VectorXd> m(mean, dy);
  m.setZero();
  for (int c = 0; c < gmm.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    logh[k] /= s;  // now h_k
    if (logh[k] > 0.0) m += logh[k] * mk[k];
  }
  if (cov != nullptr) gmr_covariance(gmm, dx, dy, logh, mk, m, cov);
  return m.allFinite();
}

GmrWorkspace::GmrWorkspace(int max_dim, int max_points_, int max_components_)
    : max_points(max_points_),
      max_components(max_components_),
      u(static_cast<std::size_t>(max_dim) * static_cast<std::size_t>(max_points_)),
      logh(static_cast<std::size_t>(max_points_) * static_cast<std::size_t>(max_components_)),
      pk(static_cast<std::size_t>(max_dim) * static_cast<std::size_t>(max_points_) *
         static_cast<std::size_t>(max_components_)),
      sub(static_cast<std::size_t>(max_dim) * static_cast<std::size_t>(max_points_)),
      lse(2 * static_cast<std::size_t>(max_points_)) {}

bool gmr_predict_batch(const Gmm& gmm, int dx, int dy,
                       const Eigen::Ref<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>& inputs, MatrixMap out,
                       GmrWorkspace& ws) {
  const int y0 = gmm.dim - dy;
  const Eigen::Index n = inputs.cols();
  const int m = gmm.components;
  if (!gmm.valid || dx < 1 || dy < 1 || dx > y0 || inputs.rows() < dx || n > ws.max_points || m > ws.max_components)
    return false;
  MatrixMap u(ws.u.data(), dx, n);
  MatrixMap logh(ws.logh.data(), n, m);
  Eigen::Map<Eigen::VectorXd> lse(ws.lse.data(), n);
  const auto xin = inputs.topRows(dx);
  for (int c = 0; c < m; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!gmm.active[k]) {
      logh.col(c).setConstant(-std::numeric_limits<double>::infinity());
      continue;
    }
    const MatrixMax& L = gmm.chol[k];
    u.noalias() = xin.colwise() - gmm.mean[k].head(dx);
    L.topLeftCorner(dx, dx).triangularView<Eigen::Lower>().solveInPlace(u);
    double hld = 0.0;
    for (int i = 0; i < dx; ++i) hld += std::log(L(i, i));
    logh.col(c).array() = (std::log(gmm.weight[k]) - hld) - 0.5 * u.colwise().squaredNorm().transpose().array();
    MatrixMap p(ws.pk.data() + static_cast<std::size_t>(c) * static_cast<std::size_t>(dy) * static_cast<std::size_t>(n),
                dy, n);
    p.noalias() = L.block(y0, 0, dy, dx) * u;
    p.colwise() += gmm.mean[k].tail(dy);
  }
  lse = logh.rowwise().maxCoeff();
  logh.array() = (logh.colwise() - lse).array().exp();
  lse = logh.rowwise().sum();
  logh.array().colwise() /= lse.array();
  out.setZero();
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) continue;
    MatrixMap p(ws.pk.data() + static_cast<std::size_t>(c) * static_cast<std::size_t>(dy) * static_cast<std::size_t>(n),
                dy, n);
    out.array() += p.array().rowwise() * logh.col(c).transpose().array();
  }
  return out.allFinite();
}

namespace {

// Component c of the GMR at the n points of the SoA set z (row stride ld): u = L_xx^-1 (x - mu_x)
// (the top-left block of L^-1: L_xx^-1 x - (L^-1 mu)_x, as EM whitens), log h_c = log alpha_c -
// log|L_xx| - |u|^2 / 2 into logh.col(c) and E_c[y|x] = mu_y + L_yx u into p (dy x n, row-major).
void fitted_component(const Gmm& gmm, int c, int dx, int dy, const double* z, Eigen::Index ld, Eigen::Index n,
                      MatrixMap logh, kernels::SoaMap p, GmrWorkspace& ws) {
  const auto k = static_cast<std::size_t>(c);
  const MatrixMax& L = gmm.chol[k];
  const MatrixMax& P = gmm.chol_inv[k];
  VectorMax off(dx);
  off.noalias() = P.topLeftCorner(dx, dx).triangularView<Eigen::Lower>() * gmm.mean[k].head(dx);
  kernels::whiten_rows(z, ld, n, dx, P.data(), P.outerStride(), off.data(), &logh(0, c), ws.u.data(), n);
  double hld = 0.0;
  for (int i = 0; i < dx; ++i) hld += std::log(L(i, i));
  kernels::log_density(std::log(gmm.weight[k]) - hld, &logh(0, c), n, &logh(0, c));
  const int y0 = gmm.dim - dy;
  kernels::affine_rows(ws.u.data(), n, dx, n, L.data() + y0, L.outerStride(), gmm.mean[k].data() + y0, dy, p.data(), n);
}

}  // namespace

bool gmr_predict_fitted(const Gmm& gmm, int dx, int dy, int n, int every, const EmWorkspace& ews, MatrixMap out,
                        GmrWorkspace& ws) {
  const int y0 = gmm.dim - dy;
  const int m = gmm.components;
  if (!gmm.valid || gmm.fitted_points != ews.points_serial || ews.points_dim != gmm.dim || ews.points_n != n ||
      dx < 1 || dy < 1 || dx > y0 || n > ws.max_points || m > ws.max_components || every < 1 ||
      out.cols() != (n + every - 1) / every)
    return false;
  const double* z = ews.points.data();
  const int ld = n;
  n = (n + every - 1) / every;
  if (every > 1) {  // the dx conditioning rows of points 0, every, 2 every, ... into ws.sub
    for (int r = 0; r < dx; ++r)
      for (int j = 0; j < n; ++j) ws.sub[static_cast<std::size_t>(r * n + j)] = z[r * ld + j * every];
    z = ws.sub.data();
  }
  const int zld = every > 1 ? n : ld;
  MatrixMap logh(ws.logh.data(), n, m);
  Eigen::Map<Eigen::VectorXd> lse(ws.lse.data(), n);
  const auto pk = [&](int c) {
    return kernels::SoaMap(ws.pk.data() + static_cast<std::size_t>(c) * static_cast<std::size_t>(dy * n), dy, n);
  };
  bool first = true;
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) continue;
    fitted_component(gmm, c, dx, dy, z, zld, n, logh, pk(c), ws);
    if (first)
      lse = logh.col(c);
    else
      lse = lse.cwiseMax(logh.col(c));
    first = false;
  }
  if (first) return false;
  Eigen::Map<Eigen::VectorXd> sum(ws.lse.data() + n, n);  // lse holds 2 x max_points
  sum.setZero();
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) continue;
    kernels::exp_shifted(&logh(0, c), lse.data(), n, &logh(0, c), sum.data());
  }
  kernels::SoaMap acc(ws.u.data(), dy, n);  // u is free again (dy <= max_dim rows)
  acc.setZero();
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) continue;
    kernels::divide_accumulate(&logh(0, c), sum.data(), n, pk(c).data(), n, dy, acc.data(), n);
  }
  out = acc;
  return out.allFinite();
}

}  // namespace ilogmr
