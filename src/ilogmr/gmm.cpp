#include "ilogmr/gmm.hpp"

#include "ilogmr/fixed_dim.hpp"
#include "ilogmr/kernels.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace ilogmr {
namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;

void symmetrize_from_lower(MatrixMax& m) {
  const Eigen::Index d = m.rows();
  for (Eigen::Index j = 1; j < d; ++j)
    for (Eigen::Index i = 0; i < j; ++i) m(i, j) = m(j, i);
}

// In-place Cholesky of the lower triangle of the d x d matrix L (Sigma = L L^T), right-looking
// by columns: column j is scaled by its pivot, then subtracted from the later columns (axpys on
// contiguous column segments), so every entry gets its products subtracted in the order of k, as
// the textbook's left-looking loops do. The strict upper triangle is left alone. False when a
// pivot is not positive (or not a number). Plain loops: at d <= 40 Eigen's blocked routines spend
// most of their time on set-up.
template <class Dim>
bool cholesky_in_place(double* a, Dim dim) {  // column-major, leading dimension d
  const int d = dim;
  const auto at = [d](int i, int j) { return static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * d; };
#pragma GCC unroll 12
  for (int j = 0; j < d; ++j) {
    const double x = a[at(j, j)];
    if (!(x > 0.0)) return false;
    const double ljj = std::sqrt(x);
    a[at(j, j)] = ljj;
    double* cj = a + at(0, j);
#pragma GCC unroll 12
    for (int i = j + 1; i < d; ++i) cj[i] /= ljj;
#pragma GCC unroll 12
    for (int c = j + 1; c < d; ++c) {
      const double lcj = cj[c];
      double* cc = a + at(0, c);
#pragma GCC unroll 12
      for (int i = c; i < d; ++i) cc[i] -= cj[i] * lcj;
    }
  }
  return true;
}

// P = L^-1 for the lower triangular d x d L, a column at a time by forward substitution on the
// unit vector: once P(k, j) is final its multiple of L's column k is added to the entries below
// it (contiguous axpys), so P(i, j) = -(sum over k = j..i-1 of L(i, k) P(k, j), in the order of
// k) / L(i, i). P (column-major, leading dimension d) must be zero on entry.
template <class Dim>
bool lower_inverse_in_place(const double* a, double* p, Dim dim) {
  const int d = dim;
  const auto at = [d](int i, int j) { return static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * d; };
#pragma GCC unroll 12
  for (int j = 0; j < d; ++j) {
    double* pj = p + at(0, j);
#pragma GCC unroll 12
    for (int k = j; k < d; ++k) {
      pj[k] = k == j ? 1.0 / a[at(k, k)] : -pj[k] / a[at(k, k)];
      const double pkj = pj[k];
      const double* ck = a + at(0, k);
#pragma GCC unroll 12
      for (int i = k + 1; i < d; ++i) pj[i] += ck[i] * pkj;
    }
  }
  return true;
}

bool cholesky_lower(MatrixMax& L, int d) {
  return with_fixed_dim(d, [&](auto dim) { return cholesky_in_place(L.data(), dim); });
}

void lower_inverse(const MatrixMax& L, int d, MatrixMax& P) {
  P.setZero(d, d);
  with_fixed_dim(d, [&](auto dim) { return lower_inverse_in_place(L.data(), P.data(), dim); });
}

}  // namespace

void Gmm::resize(int d, int m) {
  dim = d;
  components = m;
  valid = false;
  factors_current = false;
  for (int k = 0; k < kMaxComponents; ++k) {
    const auto i = static_cast<std::size_t>(k);
    mean[i].resize(d);
    cov[i].resize(d, d);
    chol[i].resize(d, d);
    chol_inv[i].resize(d, d);
    active[i] = false;
    weight[i] = 0.0;
    half_log_det[i] = 0.0;
  }
}

bool Gmm::factorize(int k, double reg) {
  const auto i = static_cast<std::size_t>(k);
  MatrixMax& L = chol[i];
  double boost = 0.0;
  const double step = std::max(reg, 1e-10);
  for (int attempt = 0; attempt < 8; ++attempt) {
    L = cov[i];
    if (boost > 0.0) L.diagonal().array() += boost;
    if (cholesky_lower(L, dim)) {
      double h = 0.0;
      for (int d = 0; d < dim; ++d) h += std::log(L(d, d));
      if (std::isfinite(h)) {
        if (boost > 0.0) cov[i].diagonal().array() += boost;  // keep cov consistent with L
        L.triangularView<Eigen::StrictlyUpper>().setZero();
        half_log_det[i] = h;
        lower_inverse(L, dim, chol_inv[i]);
        return chol_inv[i].allFinite();
      }
    }
    boost = boost == 0.0 ? step : boost * 100.0;
  }
  return false;
}

bool Gmm::finite() const {
  if (dim <= 0 || components <= 0) return false;
  bool any = false;
  for (int k = 0; k < components; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!active[i]) continue;
    any = true;
    if (!(weight[i] > 0.0) || !std::isfinite(weight[i])) return false;
    if (!mean[i].allFinite() || !cov[i].allFinite()) return false;
  }
  return any;
}

EmWorkspace::EmWorkspace(int max_dim_, int max_points_, int max_components_)
    : max_dim(max_dim_),
      max_points(max_points_),
      max_components(max_components_),
      points(static_cast<std::size_t>(max_dim_) * static_cast<std::size_t>(max_points_)),
      centered(static_cast<std::size_t>(max_dim_) * static_cast<std::size_t>(max_points_)),
      sums(static_cast<std::size_t>(max_dim_) * static_cast<std::size_t>(max_components_)),
      logp(static_cast<std::size_t>(max_points_) * static_cast<std::size_t>(max_components_)),
      resp(static_cast<std::size_t>(max_points_) * static_cast<std::size_t>(max_components_)),
      lse(static_cast<std::size_t>(max_points_)),
      scratch(static_cast<std::size_t>(max_points_)),
      centers(static_cast<std::size_t>(max_dim_) * static_cast<std::size_t>(max_components_)),
      assign(static_cast<std::size_t>(max_points_)),
      label(static_cast<std::size_t>(max_points_)) {}

void load_points(ConstMatrixMap data, EmWorkspace& ws) {
  ws.points_dim = static_cast<int>(data.rows());
  ws.points_n = static_cast<int>(data.cols());
  ++ws.points_serial;
  kernels::SoaMap(ws.points.data(), data.rows(), data.cols()) = data;
}

double* begin_points(int d, int n, EmWorkspace& ws) {
  if (d < 0 || n < 0 || d > ws.max_dim || n > ws.max_points) return nullptr;
  ws.points_dim = d;
  ws.points_n = n;
  ++ws.points_serial;
  return ws.points.data();
}

namespace {

// log(alpha_k) + log N(z | mu_k, Sigma_k) of every point in ws.points into logp.col(c): the
// whitened points u = L_k^-1 z - L_k^-1 mu_k are formed a block of points at a time (one pass
// over the lower triangle of L_k^-1, no d x n product stored) and only their squared norms kept.
void component_log_density(const Gmm& gmm, int c, const EmWorkspace& ws, MatrixMap logp) {
  const auto k = static_cast<std::size_t>(c);
  const int d = ws.points_dim;
  const Eigen::Index n = ws.points_n;
  VectorMax off(d);
  off.noalias() = gmm.chol_inv[k].triangularView<Eigen::Lower>() * gmm.mean[k];
  kernels::whiten_rows(ws.points.data(), n, n, d, gmm.chol_inv[k].data(), gmm.chol_inv[k].outerStride(), off.data(),
                       &logp(0, c), nullptr, 0);
  const double base = -0.5 * static_cast<double>(d) * kLog2Pi + std::log(gmm.weight[k]) - gmm.half_log_det[k];
  kernels::log_density(base, &logp(0, c), n, &logp(0, c));
}

// E-step on the points in ws.points.
double e_step_points(const Gmm& gmm, EmWorkspace& ws) {
  const Eigen::Index n = ws.points_n;
  const int m = gmm.components;
  MatrixMap logp(ws.logp.data(), n, m);
  MatrixMap resp(ws.resp.data(), n, m);
  Eigen::Map<Eigen::VectorXd> lse(ws.lse.data(), n);
  Eigen::Map<Eigen::VectorXd> sum(ws.scratch.data(), n);
  bool first = true;
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) continue;
    component_log_density(gmm, c, ws, logp);
    if (first)
      lse = logp.col(c);
    else
      lse = lse.cwiseMax(logp.col(c));
    first = false;
  }
  // log-sum-exp over components per point (arguments clamped at -700: exp underflows to
  // ~1e-304 instead of taking libm's slow underflow path; such terms are negligible).
  sum.setZero();
  for (int c = 0; c < m; ++c) {
    if (!gmm.active[static_cast<std::size_t>(c)]) {
      resp.col(c).setZero();
      continue;
    }
    kernels::exp_shifted(&logp(0, c), lse.data(), n, &resp(0, c), sum.data());
  }
  for (int c = 0; c < m; ++c)
    if (gmm.active[static_cast<std::size_t>(c)])
      kernels::divide_accumulate(&resp(0, c), sum.data(), n, nullptr, 0, 0, nullptr, 0);
  // sum_j log(sum_j) as the logs of products of kRun terms (each term in [1, M], so a product stays
  // below M^64 <= 8^64): one log per run instead of per point.
  constexpr Eigen::Index kRun = 64;
  static_assert(kMaxComponents <= 8, "M^kRun must stay finite");
  double log_sum = 0.0;
  for (Eigen::Index j0 = 0; j0 < n; j0 += kRun) {
    double prod = 1.0;
    for (Eigen::Index j = j0; j < std::min(n, j0 + kRun); ++j) prod *= sum[j];
    log_sum += std::log(prod);
  }
  return (lse.sum() + log_sum) / static_cast<double>(n);
}

// Mean and covariance of component c from responsibilities r (n) over ws.points, whose mass
// nk = sum r is given: mu = Z r / nk, Sigma = C C^T / nk + reg I with C = sqrt(r) (Z - mu), the
// lower triangle as dot products of C's rows (Structure of Arrays: contiguous), then mirrored.
void weighted_moments(const Eigen::Ref<const Eigen::VectorXd>& r, double nk, double regularization, VectorMax& mean,
                      MatrixMax& cv, EmWorkspace& ws) {
  const int d = ws.points_dim;
  const Eigen::Index n = ws.points_n;
  Eigen::Map<Eigen::RowVectorXd> sr(ws.scratch.data(), n);
  for (int t = 0; t < d; ++t) mean[t] = kernels::dot(ws.points.data() + t * n, r.data(), n) / nk;
  sr = r.transpose().array().sqrt();
  kernels::center_scale(ws.points.data(), n, d, n, mean.data(), sr.data(), ws.centered.data());
  kernels::lower_gram(ws.centered.data(), n, d, n, 1.0 / nk, cv.data(), cv.outerStride());
  symmetrize_from_lower(cv);
  cv.diagonal().array() += regularization;
}

// M-step on the points in ws.points.
void m_step_points(double regularization, Gmm& gmm, EmWorkspace& ws) {
  gmm.factors_current = false;
  const Eigen::Index n = ws.points_n;
  const int m = gmm.components;
  MatrixMap resp(ws.resp.data(), n, m);
  const double min_mass = 1e-8 * static_cast<double>(n);
  double total = 0.0;
  for (int c = 0; c < m; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!gmm.active[k]) continue;
    const double nk = resp.col(c).sum();
    if (!(nk > min_mass)) {
      gmm.active[k] = false;
      gmm.weight[k] = 0.0;
      continue;
    }
    gmm.weight[k] = nk;
    total += nk;
    weighted_moments(resp.col(c), nk, regularization, gmm.mean[k], gmm.cov[k], ws);
  }
  for (int c = 0; c < m; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (gmm.active[k]) gmm.weight[k] /= total;
  }
}

}  // namespace

namespace {

// k-means++ seeding into centers (d x m) from the points in ws.points: first centre uniform, then
// proportional to the squared distance to the nearest chosen centre. Re-seeded on every call:
// deterministic. d2: n scratch.
void kmeans_seed(const EmWorkspace& ws, int m, std::uint64_t seed, MatrixMap centers, Eigen::Map<Eigen::VectorXd> d2) {
  const int n = ws.points_n;
  const kernels::ConstSoaMap Z(ws.points.data(), ws.points_dim, n);
  SplitMix64 rng(seed);
  const int first = static_cast<int>(rng.next() % static_cast<std::uint64_t>(n));
  centers.col(0) = Z.col(first);
  kernels::sq_distances(ws.points.data(), n, ws.points_dim, n, centers.col(0).data(), d2.data(), false);
  for (int c = 1; c < m; ++c) {
    const double total = d2.sum();
    int pick = 0;
    if (total > 0.0 && std::isfinite(total)) {
      const double u = rng.uniform() * total;
      double acc = 0.0;
      pick = n - 1;
      for (int i = 0; i < n; ++i) {
        acc += d2[i];
        if (acc > u && d2[i] > 0.0) {
          pick = i;
          break;
        }
      }
    }
    centers.col(c) = Z.col(pick);
    kernels::sq_distances(ws.points.data(), n, ws.points_dim, n, centers.col(c).data(), d2.data(), true);
  }
}

// One Lloyd assignment of the points in ws.points: each to its nearest centre (ties to the lower
// centre), distances per centre over the Structure of Arrays, the nearest kept centre by centre
// (a loop over the points that vectorizes). True if an assignment changed (or `first`).
bool kmeans_assign(const EmWorkspace& ws, ConstMatrixMap centers, MatrixMap dist, int* assign, int* label, bool first) {
  const Eigen::Index n = ws.points_n;
  const Eigen::Index m = centers.cols();
  for (Eigen::Index c = 0; c < m; ++c)
    kernels::sq_distances(ws.points.data(), n, ws.points_dim, n, centers.col(c).data(), &dist(0, c), false);
  double* __restrict best = &dist(0, 0);  // becomes the distance to the nearest centre so far
  int* __restrict lab = label;
  std::fill(lab, lab + n, 0);
  for (int c = 1; c < m; ++c) {
    const double* __restrict dc = &dist(0, c);
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool nearer = dc[i] < best[i];
      best[i] = nearer ? dc[i] : best[i];
      lab[i] = nearer ? c : lab[i];
    }
  }
  bool changed = first;
  for (Eigen::Index i = 0; i < n; ++i) {
    changed |= assign[i] != lab[i];
    assign[i] = lab[i];
  }
  return changed;
}

// Lloyd update: each centre to the mean of its points (an empty cluster keeps its centre).
void kmeans_update(ConstMatrixMap data, const int* assign, MatrixMap sums, MatrixMap centers) {
  sums.setZero();
  std::array<int, kMaxComponents> cnt{};
  const Eigen::Index n = data.cols();
  with_fixed_dim(static_cast<int>(data.rows()), [&](auto dim) {  // raw columns, unrolled
    const int d = dim;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double* x = data.data() + i * d;
      double* s = sums.data() + assign[i] * d;
#pragma GCC unroll 12
      for (int r = 0; r < d; ++r) s[r] += x[r];
      ++cnt[static_cast<std::size_t>(assign[i])];
    }
    return true;
  });
  for (Eigen::Index c = 0; c < centers.cols(); ++c) {
    const int k = cnt[static_cast<std::size_t>(c)];
    if (k > 0) centers.col(c) = sums.col(c) / k;
  }
}

// Hard M-step (one-hot responsibilities from assign). A cluster with too few points for a
// covariance gets the diagonal covariance of the whole set instead.
void hard_m_step(ConstMatrixMap data, const int* assign, double regularization, Gmm& gmm, EmWorkspace& ws) {
  const int d = static_cast<int>(data.rows());
  const int n = static_cast<int>(data.cols());
  const int m = gmm.components;
  std::array<int, kMaxComponents> cnt{};
  MatrixMap resp(ws.resp.data(), n, m);
  resp.setZero();
  for (int i = 0; i < n; ++i) {
    resp(i, assign[i]) = 1.0;
    ++cnt[static_cast<std::size_t>(assign[i])];
  }
  for (std::size_t k = 0; k < static_cast<std::size_t>(m); ++k) gmm.active[k] = cnt[k] > 0;
  m_step_points(regularization, gmm, ws);
  bool small = false;
  for (std::size_t k = 0; k < static_cast<std::size_t>(m); ++k) small |= cnt[k] > 0 && cnt[k] <= d;
  if (!small) return;
  const VectorMax gmean = data.rowwise().mean();
  VectorMax gvar(d);
  for (int r = 0; r < d; ++r) gvar[r] = (data.row(r).array() - gmean[r]).square().sum() / n;
  for (std::size_t k = 0; k < static_cast<std::size_t>(m); ++k) {
    if (cnt[k] == 0 || cnt[k] > d) continue;
    gmm.cov[k].setZero();
    gmm.cov[k].diagonal() = gvar;
    gmm.cov[k].diagonal().array() += regularization;
  }
}

// kmeans_init on points already in ws.points (the same as `data`).
// Returns the Lloyd updates run (the assignments are one more).
int kmeans_init_loaded(ConstMatrixMap data, int components, const EmOptions& options, Gmm& gmm, EmWorkspace& ws) {
  const int d = static_cast<int>(data.rows());
  const int n = static_cast<int>(data.cols());
  const int m = components;
  gmm.resize(d, m);
  MatrixMap centers(ws.centers.data(), d, m);
  kmeans_seed(ws, m, options.seed, centers, Eigen::Map<Eigen::VectorXd>(ws.scratch.data(), n));
  // Lloyd iterations; the last pass only assigns.
  MatrixMap dist(ws.logp.data(), n, m);
  int updates = 0;
  for (int it = 0; it <= options.kmeans_iterations; ++it) {
    const bool changed =
        kmeans_assign(ws, ConstMatrixMap(ws.centers.data(), d, m), dist, ws.assign.data(), ws.label.data(), it == 0);
    if (it == options.kmeans_iterations || !changed) break;
    kmeans_update(data, ws.assign.data(), MatrixMap(ws.sums.data(), d, m), centers);
    ++updates;
  }
  hard_m_step(data, ws.assign.data(), options.regularization, gmm, ws);
  return updates;
}

}  // namespace

void kmeans_init(ConstMatrixMap data, int components, const EmOptions& options, Gmm& gmm, EmWorkspace& ws) {
  load_points(data, ws);
  kmeans_init_loaded(data, components, options, gmm, ws);
}

double e_step(ConstMatrixMap data, const Gmm& gmm, EmWorkspace& ws) {
  load_points(data, ws);
  return e_step_points(gmm, ws);
}

void m_step(ConstMatrixMap data, double regularization, Gmm& gmm, EmWorkspace& ws) {
  load_points(data, ws);
  m_step_points(regularization, gmm, ws);
}

namespace {

bool factorize_all(Gmm& gmm, double reg) {
  bool any = false;
  for (int c = 0; c < gmm.components; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (!gmm.active[k]) continue;
    if (!gmm.factorize(c, reg)) {
      gmm.active[k] = false;
      gmm.weight[k] = 0.0;
      continue;
    }
    any = true;
  }
  if (!any) return false;
  double total = 0.0;
  for (int c = 0; c < gmm.components; ++c)
    total += gmm.active[static_cast<std::size_t>(c)] ? gmm.weight[static_cast<std::size_t>(c)] : 0.0;
  if (!(total > 0.0)) return false;
  for (int c = 0; c < gmm.components; ++c) gmm.weight[static_cast<std::size_t>(c)] /= total;
  gmm.factors_current = true;
  return true;
}

}  // namespace

namespace {

// A k-means++ start, factorized (its Lloyd updates into st); false when no component can be
// factorized.
bool cold_start(ConstMatrixMap data, int components, const EmOptions& options, Gmm& gmm, EmWorkspace& ws, EmStats& st) {
  st.kmeans_updates = kmeans_init_loaded(data, components, options, gmm, ws);  // fit_points loaded ws.points
  return factorize_all(gmm, options.regularization);
}

// Some active component explains less than one point (responsibilities of the last E-step).
bool starved(const Gmm& gmm, const EmWorkspace& ws, Eigen::Index n) {
  Eigen::Map<const Eigen::MatrixXd> resp(ws.resp.data(), n, gmm.components);
  for (int c = 0; c < gmm.components; ++c)
    if (gmm.active[static_cast<std::size_t>(c)] && resp.col(c).sum() < 1.0) return true;
  return false;
}

}  // namespace

namespace {

// The mixture fitted to the loaded points is valid when the fit ended well and it is finite.
EmStats finish_fit(EmStats st, Gmm& gmm, const EmWorkspace& ws) {
  gmm.fitted_points = ws.points_serial;
  gmm.valid = st.ok && gmm.finite();
  st.ok = gmm.valid;
  return st;
}

// d x n points and `components` within the workspace's sizes.
bool fits(const EmWorkspace& ws, int d, int n, int components) {
  return n >= 1 && d >= 1 && components >= 1 && d <= ws.max_dim && n <= ws.max_points &&
         components <= ws.max_components;
}

// M = 1: the maximum-likelihood Gaussian of the points is their mean and covariance, EM's fixed
// point from any start, so no EM runs: the mixture is the hard M-step a cold start would take
// (its one k-means cluster is every point), which EM's iterations leave unchanged bit for bit
// (every responsibility is exactly 1). Iterations 0, no log-likelihood, never warm-started.
EmStats fit_single(const double* data, double* colmajor, double regularization, Gmm& gmm, EmWorkspace& ws) {
  EmStats st;
  const int d = ws.points_dim;
  const int n = ws.points_n;
  gmm.resize(d, 1);
  std::fill_n(ws.assign.data(), n, 0);
  // hard_m_step reads the column-major points only for a cluster too small for a covariance.
  if (data == nullptr && n <= d) MatrixMap(colmajor, d, n) = kernels::ConstSoaMap(ws.points.data(), d, n);
  hard_m_step(ConstMatrixMap(data != nullptr ? data : colmajor, d, n), ws.assign.data(), regularization, gmm, ws);
  st.ok = factorize_all(gmm, regularization);
  return finish_fit(st, gmm, ws);
}

// fit_gmm on the points in ws.points (d x n); a k-means++ start runs on `data` (the same points,
// column-major) when given, else on their copy into colmajor.
EmStats fit_points(const double* data, double* colmajor, int components, const EmOptions& options, bool warm_start,
                   Gmm& gmm, EmWorkspace& ws) {
  EmStats st;
  const int d = ws.points_dim;
  const int n = ws.points_n;
  if (!fits(ws, d, n, components)) {
    gmm.valid = false;
    return st;
  }
  if (components == 1) return fit_single(data, colmajor, options.regularization, gmm, ws);
  const auto cold = [&]() {
    if (data == nullptr) {
      MatrixMap(colmajor, d, n) = kernels::ConstSoaMap(ws.points.data(), d, n);
      data = colmajor;
    }
    return cold_start(ConstMatrixMap(data, d, n), components, options, gmm, ws, st);
  };
  bool warm = warm_start && gmm.valid && gmm.dim == d && gmm.components == components && gmm.finite();
  // The previous fit's factors serve when nothing moved since (no new samples: restandardize()
  // left the mixture alone).
  if (warm && !gmm.factors_current && !factorize_all(gmm, options.regularization)) warm = false;
  if (!warm && !cold()) {
    gmm.valid = false;
    return st;
  }
  st.warm_started = warm;
  double prev = -std::numeric_limits<double>::infinity();
  int it = 0;
  for (;;) {
    const double ll = e_step_points(gmm, ws);
    // A warm start whose mixture does not describe the new set (no finite likelihood, or a
    // component starved at the first E-step): start afresh from k-means++.
    if (std::isfinite(ll)) st.mean_log_likelihood = ll;
    if (warm && (!std::isfinite(ll) || (it == 0 && starved(gmm, ws, n)))) {
      warm = false;
      st.warm_started = false;
      if (!cold()) break;
      prev = -std::numeric_limits<double>::infinity();
      it = 0;
      continue;
    }
    if (!std::isfinite(ll)) break;
    if (it > 0 && ll - prev < options.tolerance) {
      st.ok = true;
      break;
    }
    prev = ll;
    m_step_points(options.regularization, gmm, ws);
    ++it;
    if (!factorize_all(gmm, options.regularization)) break;
    if (it >= (st.warm_started ? options.max_iterations_warm : options.max_iterations)) {
      st.ok = true;
      break;
    }
  }
  st.iterations = it;
  return finish_fit(st, gmm, ws);
}

}  // namespace

EmStats fit_gmm(ConstMatrixMap data, int components, const EmOptions& options, bool warm_start, Gmm& gmm,
                EmWorkspace& ws) {
  if (!fits(ws, static_cast<int>(data.rows()), static_cast<int>(data.cols()), components)) {
    gmm.valid = false;
    return EmStats{};
  }
  load_points(data, ws);
  return fit_points(data.data(), nullptr, components, options, warm_start, gmm, ws);
}

EmStats fit_gmm_loaded(int components, const EmOptions& options, bool warm_start, Gmm& gmm, EmWorkspace& ws,
                       double* colmajor) {
  return fit_points(nullptr, colmajor, components, options, warm_start, gmm, ws);
}

}  // namespace ilogmr
