#include "ilogmr/gmr.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "ilogmr/gmm.hpp"

namespace {

using ilogmr::ConstMatrixMap;
using ilogmr::Gmm;

TEST(Gmr, OneComponentEqualsLinearLeastSquares) {
  const int dx = 3, dy = 2, n = 500, d = dx + dy;
  std::mt19937_64 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(dy, dx);
  A << 1.0, -2.0, 0.5, 0.3, 0.0, 4.0;
  Eigen::Vector2d b(0.7, -1.2);
  Eigen::MatrixXd data(d, n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd x(dx);
    for (int k = 0; k < dx; ++k) x[k] = g(rng) * (k + 1);
    data.col(i).head(dx) = x;
    data.col(i).tail(dy) = A * x + b + 0.3 * Eigen::Vector2d(g(rng), g(rng));
  }
  ilogmr::EmWorkspace ws(d, n, 1);
  Gmm gm;
  ilogmr::EmOptions o;
  o.regularization = 0.0;
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), d, n), 1, o, false, gm, ws).ok);
  // OLS with intercept.
  Eigen::MatrixXd X(n, dx + 1);
  X.leftCols(dx) = data.topRows(dx).transpose();
  X.col(dx).setOnes();
  const Eigen::MatrixXd beta = X.colPivHouseholderQr().solve(data.bottomRows(dy).transpose());
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd xq(dx);
    for (int k = 0; k < dx; ++k) xq[k] = 2.0 * g(rng);
    Eigen::Vector2d m;
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, xq.data(), m.data(), nullptr));
    Eigen::VectorXd xe(dx + 1);
    xe << xq, 1.0;
    const Eigen::VectorXd ols = beta.transpose() * xe;
    EXPECT_LT((m - ols).cwiseAbs().maxCoeff(), 1e-9) << m.transpose() << " vs " << ols.transpose();
  }
}

// A random valid mixture with factors.
Gmm random_mixture(int d, int m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Gmm gm;
  gm.resize(d, m);
  double tot = 0.0;
  for (int k = 0; k < m; ++k) {
    const auto u = static_cast<std::size_t>(k);
    gm.active[u] = true;
    gm.weight[u] = 0.2 + std::abs(g(rng));
    tot += gm.weight[u];
    for (int i = 0; i < d; ++i) gm.mean[u][i] = g(rng);
    Eigen::MatrixXd B(d, d);
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) B(i, j) = g(rng);
    gm.cov[u] = B * B.transpose() / d + 0.3 * Eigen::MatrixXd::Identity(d, d);
    EXPECT_TRUE(gm.factorize(k, 0.0));
  }
  for (int k = 0; k < m; ++k) gm.weight[static_cast<std::size_t>(k)] /= tot;
  gm.valid = true;
  return gm;
}

TEST(Gmr, MatchesTheExplicitFormulasOfThePaper) {
  const int dx = 4, dy = 3, d = dx + dy, m = 3;
  const Gmm gm = random_mixture(d, m, 21);
  std::mt19937_64 rng(22);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd xq(dx);
    for (int i = 0; i < dx; ++i) xq[i] = 0.7 * g(rng);
    // eqs. (2)-(4) with explicit inverses and densities, and the law of total covariance.
    std::vector<double> h(m);
    std::vector<Eigen::VectorXd> mk(m);
    std::vector<Eigen::MatrixXd> ck(m);
    double hs = 0.0;
    for (int k = 0; k < m; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const Eigen::MatrixXd S = gm.cov[u];
      const Eigen::MatrixXd Sxx = S.topLeftCorner(dx, dx), Syx = S.bottomLeftCorner(dy, dx),
                            Syy = S.bottomRightCorner(dy, dy);
      const Eigen::MatrixXd Sxxi = Sxx.inverse();
      const Eigen::VectorXd dxq = xq - gm.mean[u].head(dx);
      h[u] = gm.weight[u] / std::sqrt(Sxx.determinant()) * std::exp(-0.5 * dxq.dot(Sxxi * dxq));
      hs += h[u];
      mk[u] = gm.mean[u].tail(dy) + Syx * Sxxi * dxq;
      ck[u] = Syy - Syx * Sxxi * Syx.transpose();
    }
    Eigen::VectorXd mref = Eigen::VectorXd::Zero(dy);
    Eigen::MatrixXd cref = Eigen::MatrixXd::Zero(dy, dy);
    for (int k = 0; k < m; ++k) {
      const auto u = static_cast<std::size_t>(k);
      h[u] /= hs;
      mref += h[u] * mk[u];
      cref += h[u] * (ck[u] + mk[u] * mk[u].transpose());
    }
    cref -= mref * mref.transpose();
    Eigen::VectorXd mean(dy);
    Eigen::MatrixXd cov(dy, dy);
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, xq.data(), mean.data(), cov.data()));
    EXPECT_LT((mean - mref).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((cov - cref).cwiseAbs().maxCoeff(), 1e-10);
  }
}

// Options::bounded_extrapolation: each component's E_k[y|x] at its whitened offset capped at the
// radius, by the explicit formulas (u = Sxx^-1/2 (x - mu) along the offset: the capped point is
// mu + (r / |u|) (x - mu)); the responsibilities at the true x. Far queries move.
TEST(Gmr, ACappedOffsetTakesEachComponentsRegressionAtItsEllipsoidsEdge) {
  const int dx = 2, dy = 2, d = dx + dy, m = 3;
  const Gmm gm = random_mixture(d, m, 41);
  const double r = ilogmr::chi_radius_95(dx);
  EXPECT_NEAR(r, std::sqrt(-2.0 * std::log(0.05)), 1e-12);  // two dof: the exponential's quantile
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  int moved = 0;
  for (int t = 0; t < 40; ++t) {
    Eigen::VectorXd xq(dx);
    for (int i = 0; i < dx; ++i) xq[i] = (t % 2 == 0 ? 0.1 : 4.0) * g(rng);
    std::vector<double> h(m);
    Eigen::VectorXd mref = Eigen::VectorXd::Zero(dy);
    double hs = 0.0;
    bool capped = false;
    for (int k = 0; k < m; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const Eigen::MatrixXd S = gm.cov[u];
      const Eigen::MatrixXd Sxx = S.topLeftCorner(dx, dx), Syx = S.bottomLeftCorner(dy, dx);
      const Eigen::VectorXd off = xq - gm.mean[u].head(dx);
      const double maha = std::sqrt(off.dot(Sxx.inverse() * off));
      h[u] = gm.weight[u] / std::sqrt(Sxx.determinant()) * std::exp(-0.5 * maha * maha);
      hs += h[u];
      const double shrink = maha > r ? r / maha : 1.0;
      capped = capped || shrink < 1.0;
      mref += h[u] * (gm.mean[u].tail(dy) + Syx * Sxx.inverse() * (shrink * off));
    }
    mref /= hs;
    Eigen::VectorXd mean(dy), plain(dy);
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, xq.data(), mean.data(), nullptr, r));
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, xq.data(), plain.data(), nullptr));
    EXPECT_LT((mean - mref).cwiseAbs().maxCoeff(), 1e-10);
    if (capped) moved += (mean - plain).norm() > 1e-6 ? 1 : 0;
    Eigen::VectorXd wide(dy);  // a cap no offset reaches: the plain GMR, bit for bit
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, xq.data(), wide.data(), nullptr, 1e300));
    EXPECT_EQ(wide, plain);
  }
  EXPECT_GT(moved, 10);  // the far queries (every second one, offsets ~4 sd)
}

TEST(Gmr, BatchEqualsPointwise) {
  const int dx = 5, dy = 2, d = dx + dy, m = 2, n = 64;
  const Gmm gm = random_mixture(d, m, 5);
  Eigen::MatrixXd in = Eigen::MatrixXd::Random(d, n);
  Eigen::MatrixXd out(dy, n);
  ilogmr::GmrWorkspace ws(d, n, m);
  ASSERT_TRUE(ilogmr::gmr_predict_batch(gm, dx, dy, in, ilogmr::MatrixMap(out.data(), dy, n), ws));
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd mean(dy);
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, in.col(j).data(), mean.data(), nullptr));
    EXPECT_LT((mean - out.col(j)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// n points in d dims, groups of points (j % groups) shifted by `shift` along dimension `axis`,
// a mixture of m components fitted by EM, which leaves the points in its workspace (the state
// the fitted-point paths of GMR expect).
struct FittedMixture {
  FittedMixture(int d, int m, int n, std::uint64_t seed, int groups, int axis, double shift)
      : data(d, n), ews(d, n, m), gws(d, n, m) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < d; ++i) data(i, j) = g(rng) + (j % groups) * (i == axis ? shift : 0.0);
    ilogmr::EmOptions o;
    ok = ilogmr::fit_gmm(ConstMatrixMap(data.data(), d, n), m, o, false, gm, ews).ok;
  }
  Eigen::MatrixXd data;
  ilogmr::EmWorkspace ews;
  ilogmr::GmrWorkspace gws;
  Gmm gm;
  bool ok = false;
};

TEST(Gmr, FittedPointsReuseTheEStepAndEqualTheBatch) {
  const int dx = 6, dy = 2, m = 3, n = 150;
  FittedMixture f(dx + dy, m, n, 31, 3, 0, 3.0);
  ASSERT_TRUE(f.ok);
  Eigen::MatrixXd a(dy, n), b(dy, n);
  ASSERT_TRUE(ilogmr::gmr_predict_fitted(f.gm, dx, dy, n, 1, f.ews, ilogmr::MatrixMap(a.data(), dy, n), f.gws));
  ASSERT_TRUE(ilogmr::gmr_predict_batch(f.gm, dx, dy, f.data, ilogmr::MatrixMap(b.data(), dy, n), f.gws));
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-10);
  // every second point (0, 2, ..., 148): the same values as those columns, bit for bit (a point's
  // arithmetic does not depend on where it falls); the output's width must match
  Eigen::MatrixXd h(dy, n / 2);
  ASSERT_TRUE(ilogmr::gmr_predict_fitted(f.gm, dx, dy, n, 2, f.ews, ilogmr::MatrixMap(h.data(), dy, n / 2), f.gws));
  for (int j = 0; j < n / 2; ++j) EXPECT_TRUE((h.col(j).array() == a.col(2 * j).array()).all()) << j;
  Eigen::MatrixXd t(dy, 50);
  ASSERT_TRUE(ilogmr::gmr_predict_fitted(f.gm, dx, dy, n, 3, f.ews, ilogmr::MatrixMap(t.data(), dy, 50), f.gws));
  EXPECT_TRUE((t.col(49).array() == a.col(147).array()).all());
  EXPECT_FALSE(
      ilogmr::gmr_predict_fitted(f.gm, dx, dy, n, 2, f.ews, ilogmr::MatrixMap(h.data(), dy, n / 2 - 1), f.gws));
  // another fit on the same workspace replaces the points: the first mixture's fitted path refuses
  Gmm other;
  ASSERT_TRUE(
      ilogmr::fit_gmm(ConstMatrixMap(f.data.data(), dx + dy, n - 1), m, ilogmr::EmOptions{}, false, other, f.ews).ok);
  EXPECT_FALSE(
      ilogmr::gmr_predict_fitted(f.gm, dx, dy, n - 1, 1, f.ews, ilogmr::MatrixMap(a.data(), dy, n - 1), f.gws));
  EXPECT_TRUE(
      ilogmr::gmr_predict_fitted(other, dx, dy, n - 1, 1, f.ews, ilogmr::MatrixMap(a.data(), dy, n - 1), f.gws));
}

// The marginal of mixture component k over dims `keep` (a Gaussian's marginal: the blocks).
Gmm marginal(const Gmm& gm, const std::vector<int>& keep) {
  Gmm mg;
  const int d = static_cast<int>(keep.size());
  mg.resize(d, gm.components);
  for (int k = 0; k < gm.components; ++k) {
    const auto u = static_cast<std::size_t>(k);
    mg.active[u] = gm.active[u];
    mg.weight[u] = gm.weight[u];
    for (int i = 0; i < d; ++i) {
      mg.mean[u][i] = gm.mean[u][keep[static_cast<std::size_t>(i)]];
      for (int j = 0; j < d; ++j)
        mg.cov[u](i, j) = gm.cov[u](keep[static_cast<std::size_t>(i)], keep[static_cast<std::size_t>(j)]);
    }
    EXPECT_TRUE(mg.factorize(k, 0.0));
  }
  mg.valid = true;
  return mg;
}

TEST(Gmr, MiddleDimensionsAreMarginalisedOut) {
  // [x (3), b (4), y (2)]: conditioning on x only equals the GMR of the marginal over [x, y],
  // in the mean and the covariance, pointwise, in batch and on fitted points.
  const int dx = 3, db = 4, dy = 2, d = dx + db + dy, m = 3, n = 80;
  const Gmm gm = random_mixture(d, m, 31);
  const Gmm mg = marginal(gm, {0, 1, 2, 7, 8});
  std::mt19937_64 rng(32);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd in(d, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < d; ++i) in(i, j) = 0.8 * g(rng);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd a(dy), b(dy);
    Eigen::MatrixXd ca(dy, dy), cb(dy, dy);
    ASSERT_TRUE(ilogmr::gmr_predict(gm, dx, dy, in.col(j).data(), a.data(), ca.data()));
    ASSERT_TRUE(ilogmr::gmr_predict(mg, dx, dy, in.col(j).data(), b.data(), cb.data()));
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((ca - cb).cwiseAbs().maxCoeff(), 1e-10);
  }
  ilogmr::GmrWorkspace ws(d, n, m);
  Eigen::MatrixXd out(dy, n);
  ASSERT_TRUE(ilogmr::gmr_predict_batch(gm, dx, dy, in, ilogmr::MatrixMap(out.data(), dy, n), ws));
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd b(dy);
    ASSERT_TRUE(ilogmr::gmr_predict(mg, dx, dy, in.col(j).data(), b.data(), nullptr));
    EXPECT_LT((out.col(j) - b).cwiseAbs().maxCoeff(), 1e-10);
  }
  ilogmr::EmWorkspace ews(d, n, m);
  ilogmr::load_points(ConstMatrixMap(in.data(), d, n), ews);
  Gmm gl = gm;  // as if fitted on `in`
  gl.fitted_points = ews.points_serial;
  Eigen::MatrixXd fit(dy, n);
  ASSERT_TRUE(ilogmr::gmr_predict_fitted(gl, dx, dy, n, 1, ews, ilogmr::MatrixMap(fit.data(), dy, n), ws));
  EXPECT_LT((fit - out).cwiseAbs().maxCoeff(), 1e-10);
  // sizes that do not fit are refused
  double mean[2];
  EXPECT_FALSE(ilogmr::gmr_predict(gm, 8, 2, in.col(0).data(), mean, nullptr));
  EXPECT_FALSE(ilogmr::gmr_predict(gm, 3, 0, in.col(0).data(), mean, nullptr));
}

TEST(Gmr, FarQueriesStayFiniteInLogSpace) {
  const Gmm gm = random_mixture(3, 2, 8);
  const double xq[2] = {1e4, -1e4};  // every density underflows to 0 in linear space
  double mean[1], cov[1];
  ASSERT_TRUE(ilogmr::gmr_predict(gm, 2, 1, xq, mean, cov));
  EXPECT_TRUE(std::isfinite(mean[0]));
  EXPECT_TRUE(std::isfinite(cov[0]));
}

TEST(Gmr, InvalidMixtureIsRefused) {
  Gmm gm;
  double x[2] = {0, 0}, m[1];
  EXPECT_FALSE(ilogmr::gmr_predict(gm, 2, 1, x, m, nullptr));
}

}  // namespace
