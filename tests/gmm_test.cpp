#include "ilogmr/gmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using ilogmr::ConstMatrixMap;
using ilogmr::EmOptions;
using ilogmr::EmWorkspace;
using ilogmr::Gmm;

struct Truth {
  std::vector<double> w;
  std::vector<Eigen::VectorXd> mu;
  std::vector<Eigen::MatrixXd> cov;
};

std::vector<double> sample(const Truth& t, int n, std::uint64_t seed) {
  const int d = static_cast<int>(t.mu[0].size());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::discrete_distribution<int> pick(t.w.begin(), t.w.end());
  std::vector<double> out(static_cast<std::size_t>(d * n));
  for (int i = 0; i < n; ++i) {
    const int c = pick(rng);
    Eigen::MatrixXd L = t.cov[static_cast<std::size_t>(c)].llt().matrixL();
    Eigen::VectorXd z(d);
    for (int k = 0; k < d; ++k) z[k] = g(rng);
    Eigen::Map<Eigen::VectorXd>(&out[static_cast<std::size_t>(i * d)], d) = t.mu[static_cast<std::size_t>(c)] + L * z;
  }
  return out;
}

// M = 1 is fitted in closed form: the points' mean and (population) covariance plus the ridge,
// with no EM iteration, warm start or not.
TEST(Gmm, OneComponentIsTheSampleMeanAndCovariance) {
  Truth t;
  t.w = {1.0};
  t.mu = {Eigen::Vector3d(1, -2, 0.5)};
  Eigen::Matrix3d c;
  c << 1.0, 0.3, -0.2, 0.3, 0.8, 0.1, -0.2, 0.1, 0.5;
  t.cov = {c};
  const int n = 300;
  const auto data = sample(t, n, 5);
  const ConstMatrixMap x(data.data(), 3, n);
  const Eigen::Vector3d mean = x.rowwise().mean();
  const Eigen::Matrix3d cov = (x.colwise() - mean) * (x.colwise() - mean).transpose() / n;
  EmWorkspace ws(3, n, 2);
  EmOptions o;
  o.regularization = 1e-4;
  Gmm g;
  for (bool warm : {false, true}) {
    const auto st = ilogmr::fit_gmm(x, 1, o, warm, g, ws);
    ASSERT_TRUE(st.ok);
    EXPECT_EQ(st.iterations, 0);
    EXPECT_FALSE(st.warm_started);
    EXPECT_NEAR(g.weight[0], 1.0, 1e-15);
    EXPECT_LT((g.mean[0] - mean).norm(), 1e-12);
    EXPECT_LT((g.cov[0] - cov - 1e-4 * Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(Gmm, EmRecoversAKnownThreeComponentMixture) {
  Truth t;
  t.w = {0.5, 0.3, 0.2};
  t.mu = {Eigen::Vector2d(0, 0), Eigen::Vector2d(6, 1), Eigen::Vector2d(-2, 7)};
  Eigen::Matrix2d c0, c1, c2;
  c0 << 1.0, 0.6, 0.6, 1.0;
  c1 << 0.5, -0.2, -0.2, 0.3;
  c2 << 2.0, 0.0, 0.0, 0.2;
  t.cov = {c0, c1, c2};
  const int n = 6000;
  const auto data = sample(t, n, 11);
  EmWorkspace ws(2, n, 3);
  Gmm g;
  EmOptions o;
  o.max_iterations = 200;
  o.tolerance = 1e-8;
  o.regularization = 1e-6;
  const auto st = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 3, o, false, g, ws);
  ASSERT_TRUE(st.ok);
  EXPECT_GT(st.iterations, 1);
  for (int c = 0; c < 3; ++c) {
    // match each true component to the nearest fitted mean
    int best = 0;
    double bd = 1e300;
    for (int k = 0; k < 3; ++k) {
      const double dd = (g.mean[static_cast<std::size_t>(k)] - t.mu[static_cast<std::size_t>(c)]).norm();
      if (dd < bd) {
        bd = dd;
        best = k;
      }
    }
    const auto b = static_cast<std::size_t>(best);
    // within 4 standard errors of the mean estimate
    const double se =
        std::sqrt(t.cov[static_cast<std::size_t>(c)].diagonal().maxCoeff() / (n * t.w[static_cast<std::size_t>(c)]));
    EXPECT_LT(bd, 4.0 * se) << "component " << c;
    EXPECT_NEAR(g.weight[b], t.w[static_cast<std::size_t>(c)], 0.03) << c;
    EXPECT_LT((g.cov[b] - t.cov[static_cast<std::size_t>(c)]).cwiseAbs().maxCoeff(), 0.15) << c;
    // Cholesky factor consistent with the covariance
    EXPECT_LT((g.chol[b] * g.chol[b].transpose() - g.cov[b]).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Gmm, LogLikelihoodNeverDecreases) {
  Truth t;
  t.w = {0.6, 0.4};
  t.mu = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, -1)};
  t.cov = {Eigen::Matrix3d::Identity(), 0.5 * Eigen::Matrix3d::Identity()};
  const int n = 400;
  const auto data = sample(t, n, 3);
  EmWorkspace ws(3, n, 2);
  Gmm g;
  EmOptions o;
  o.regularization = 1e-6;
  ilogmr::kmeans_init(ConstMatrixMap(data.data(), 3, n), 2, o, g, ws);
  double prev = -1e300;
  for (int it = 0; it < 30; ++it) {
    for (int k = 0; k < 2; ++k) ASSERT_TRUE(g.factorize(k, o.regularization));
    const double ll = ilogmr::e_step(ConstMatrixMap(data.data(), 3, n), g, ws);
    EXPECT_GE(ll, prev - 1e-9) << it;
    prev = ll;
    ilogmr::m_step(ConstMatrixMap(data.data(), 3, n), o.regularization, g, ws);
  }
}

TEST(Gmm, DeterministicAndWarmStartConvergesFaster) {
  Truth t;
  t.w = {0.5, 0.5};
  t.mu = {Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 3)};
  t.cov = {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()};
  const int n = 300;
  const auto data = sample(t, n, 5);
  EmWorkspace ws(2, n, 2);
  EmOptions o;
  o.tolerance = 1e-6;
  o.max_iterations = 100;
  Gmm a, b;
  const auto sa = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 2, o, false, a, ws);
  const auto sb = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 2, o, false, b, ws);
  ASSERT_TRUE(sa.ok && sb.ok);
  EXPECT_EQ(sa.iterations, sb.iterations);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(a.mean[static_cast<std::size_t>(k)], b.mean[static_cast<std::size_t>(k)]);
    EXPECT_EQ(a.cov[static_cast<std::size_t>(k)], b.cov[static_cast<std::size_t>(k)]);
  }
  // Warm start from the converged mixture: stops almost at once, same answer.
  const auto sw = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 2, o, true, a, ws);
  ASSERT_TRUE(sw.ok);
  EXPECT_TRUE(sw.warm_started);
  EXPECT_LE(sw.iterations, 2);
  EXPECT_LT(sw.iterations, sa.iterations);
  for (int k = 0; k < 2; ++k)
    EXPECT_LT((a.mean[static_cast<std::size_t>(k)] - b.mean[static_cast<std::size_t>(k)]).norm(), 1e-3);
}

// EmStats::kmeans_updates counts the Lloyd updates a cold start ran: the uncapped run's count U
// (Lloyd stops when no assignment changes), capped by EmOptions::kmeans_iterations; 0 when warm.
TEST(Gmm, ReportsTheLloydUpdatesOfItsColdStart) {
  Truth t;
  t.w = {0.4, 0.3, 0.3};
  t.mu = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1.5, 0.5), Eigen::Vector2d(0.5, 1.5)};
  t.cov = {Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()};
  const int n = 400;
  const auto data = sample(t, n, 11);
  EmWorkspace ws(2, n, 3);
  EmOptions o;
  o.max_iterations = 1;
  o.kmeans_iterations = 100;
  Gmm g;
  const int uncapped = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 3, o, false, g, ws).kmeans_updates;
  ASSERT_GE(uncapped, 2);  // overlapping clusters: Lloyd moves more than once
  ASSERT_LT(uncapped, 100);
  for (int cap = 0; cap <= uncapped + 1; ++cap) {
    o.kmeans_iterations = cap;
    const auto st = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 3, o, false, g, ws);
    ASSERT_TRUE(st.ok);
    EXPECT_FALSE(st.warm_started);
    EXPECT_EQ(st.kmeans_updates, std::min(cap, uncapped)) << "cap " << cap;
  }
  const auto warm = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 3, o, true, g, ws);
  ASSERT_TRUE(warm.ok && warm.warm_started);
  EXPECT_EQ(warm.kmeans_updates, 0);
}

TEST(Gmm, AWarmStartReusesTheFactorsOnlyWhileTheyBelongToTheParameters) {
  Truth t;
  t.w = {0.5, 0.5};
  t.mu = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 3, 1)};
  t.cov = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity() * 0.5};
  const int n = 300;
  const auto data = sample(t, n, 9);
  EmWorkspace ws(3, n, 2);
  EmOptions o;
  o.max_iterations = 3;
  o.max_iterations_warm = 2;
  Gmm a;
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), 3, n), 2, o, false, a, ws).ok);
  EXPECT_TRUE(a.factors_current);
  // The same warm fit with the factors reused and with them recomputed: the same mixture (the weights'
  // second normalization aside).
  Gmm b = a;
  b.factors_current = false;
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), 3, n), 2, o, true, a, ws).warm_started);
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), 3, n), 2, o, true, b, ws).warm_started);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LT((a.mean[k] - b.mean[k]).norm(), 1e-12);
    EXPECT_LT((a.cov[k] - b.cov[k]).norm(), 1e-12);
  }
  // A parameter changed behind the flag's back is what the flag guards against: stale factors give
  // another fit, so resize() and every M-step clear it.
  Gmm stale = a, fresh = a;
  stale.cov[0] *= 4.0;
  fresh.cov[0] *= 4.0;
  fresh.factors_current = false;
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), 3, n), 2, o, true, stale, ws).ok);
  ASSERT_TRUE(ilogmr::fit_gmm(ConstMatrixMap(data.data(), 3, n), 2, o, true, fresh, ws).ok);
  EXPECT_GT((stale.mean[0] - fresh.mean[0]).norm() + (stale.cov[0] - fresh.cov[0]).norm(), 1e-9);
  Gmm r = a;
  r.resize(3, 2);
  EXPECT_FALSE(r.factors_current);
}

TEST(Gmm, WarmStartFallsBackWhenTheOldMixtureDoesNotFit) {
  const int n = 200;
  std::vector<double> data(2 * n);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  for (auto& v : data) v = g(rng);
  EmWorkspace ws(2, n, 2);
  EmOptions o;
  Gmm old;
  old.resize(2, 2);
  for (int k = 0; k < 2; ++k) {
    const auto u = static_cast<std::size_t>(k);
    old.active[u] = true;
    old.weight[u] = 0.5;
    old.mean[u] = Eigen::Vector2d(100.0 + k, 100.0);  // far from every point
    old.cov[u] = Eigen::Matrix2d::Identity() * 0.01;
  }
  old.valid = true;
  const auto st = ilogmr::fit_gmm(ConstMatrixMap(data.data(), 2, n), 2, o, true, old, ws);
  ASSERT_TRUE(st.ok);
  EXPECT_FALSE(st.warm_started);
  for (int k = 0; k < 2; ++k) EXPECT_LT(old.mean[static_cast<std::size_t>(k)].norm(), 3.0);
}

void expect_finite_fit(const std::vector<double>& data, int d, int n, int m) {
  EmWorkspace ws(d, std::max(n, 1), m);
  Gmm g;
  EmOptions o;
  const auto st = ilogmr::fit_gmm(ConstMatrixMap(data.data(), d, n), m, o, false, g, ws);
  ASSERT_TRUE(st.ok) << "d " << d << " n " << n << " m " << m;
  EXPECT_TRUE(g.finite());
  for (int k = 0; k < m; ++k) {
    const auto u = static_cast<std::size_t>(k);
    if (!g.active[u]) continue;
    EXPECT_TRUE(g.chol[u].allFinite());
    EXPECT_TRUE(std::isfinite(g.half_log_det[u]));
  }
}

TEST(Gmm, DegenerateDataNeverCrashesOrProducesNaN) {
  // all points identical
  expect_finite_fit(std::vector<double>(3 * 50, 1.5), 3, 50, 3);
  // a single point, more components than points
  expect_finite_fit({0.1, 0.2, 0.3}, 3, 1, 2);
  expect_finite_fit({0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, 3, 2, 3);
  // a constant dimension
  std::vector<double> c(3 * 100);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    c[static_cast<std::size_t>(3 * i)] = g(rng);
    c[static_cast<std::size_t>(3 * i + 1)] = 0.0;
    c[static_cast<std::size_t>(3 * i + 2)] = g(rng);
  }
  expect_finite_fit(c, 3, 100, 2);
  // two distinct points repeated, 8 components, 28 dimensions with fewer points than dimensions
  std::vector<double> r(28 * 20);
  for (int i = 0; i < 20; ++i)
    for (int k = 0; k < 28; ++k) r[static_cast<std::size_t>(28 * i + k)] = (i % 2) ? 1.0 : -1.0;
  expect_finite_fit(r, 28, 20, 8);
}

TEST(Gmm, ZeroRegularizationOnSingularDataStillFactorizes) {
  std::vector<double> d(2 * 30);
  for (int i = 0; i < 30; ++i) {
    d[static_cast<std::size_t>(2 * i)] = i;
    d[static_cast<std::size_t>(2 * i + 1)] = 2.0 * i;  // rank-1
  }
  EmWorkspace ws(2, 30, 1);
  Gmm g;
  EmOptions o;
  o.regularization = 0.0;
  const auto st = ilogmr::fit_gmm(ConstMatrixMap(d.data(), 2, 30), 1, o, false, g, ws);
  ASSERT_TRUE(st.ok);
  EXPECT_TRUE(g.chol[0].allFinite());
}

}  // namespace
