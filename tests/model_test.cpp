#include "ilogmr/model.hpp"

#include <gtest/gtest.h>

#include <array>

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "ilogmr/gmm.hpp"
#include "ilogmr/gmr.hpp"
#include "ilogmr/local_model.hpp"
#include "ilogmr/standardizer.hpp"

namespace {

using ilogmr::Model;
using ilogmr::Options;
using ilogmr::Prediction;
using ilogmr::Status;

// An 8-D state and a 2-D output (the arm's sizes), every other option at its default.
Options eight_by_two() {
  Options o;
  o.state_dim = 8;
  o.output_dim = 2;
  return o;
}

TEST(Model, EmptyStoreReportsAndOutputsZero) {
  Model m(eight_by_two());
  Prediction p;
  p.mean[0] = 7.0;
  const double x[8] = {};
  EXPECT_EQ(m.predict(x, p), Status::kEmptyStore);
  EXPECT_EQ(p.mean[0], 0.0);
  EXPECT_EQ(p.store_size, 0u);
  EXPECT_STREQ(ilogmr::to_string(Status::kEmptyStore), "empty store");
}

TEST(Model, ConstructorValidates) {
  Options o = eight_by_two();
  EXPECT_NO_THROW(Model{o});
  o.num_neighbors = 1;
  EXPECT_THROW(Model{o}, std::invalid_argument);
  EXPECT_THROW(Model{Options{}}, std::invalid_argument) << "no default state_dim";
}

TEST(Model, NanAndInfAreRejectedAndNeverStored) {
  Model m(eight_by_two());
  double x[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  double y[2] = {1, 2};
  x[3] = std::nan("");
  EXPECT_EQ(m.insert(x, y), Status::kInvalidInput);
  x[3] = 3;
  y[1] = INFINITY;
  EXPECT_EQ(m.insert(x, y), Status::kInvalidInput);
  EXPECT_EQ(m.size(), 0u);
  y[1] = 2;
  EXPECT_EQ(m.insert(x, y), Status::kOk);
  EXPECT_EQ(m.size(), 1u);
  Prediction p;
  x[0] = -INFINITY;
  EXPECT_EQ(m.predict(x, p), Status::kInvalidInput);
  x[0] = 0;
  EXPECT_EQ(m.predict(x, p), Status::kOk);
  EXPECT_EQ(m.insert(nullptr, y), Status::kInvalidInput);
  // a batch with one bad row stores the others
  const double xs[16] = {0, 0, 0, 0, 0, 0, 0, NAN, 1, 1, 1, 1, 1, 1, 1, 1};
  const double ys[4] = {1, 1, 2, 2};
  std::size_t ins = 0;
  EXPECT_EQ(m.insert_batch(xs, ys, 2, &ins), Status::kInvalidInput);
  EXPECT_EQ(ins, 1u);
  EXPECT_EQ(m.size(), 2u);
}

TEST(Model, StoreFullIsReported) {
  Options o;
  o.state_dim = 1;
  o.output_dim = 1;
  o.num_neighbors = 2;
  o.capacity = 3;
  Model m(o);
  const double x = 1, y = 2;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(m.insert(&x, &y), Status::kOk);
  EXPECT_EQ(m.insert(&x, &y), Status::kStoreFull);
  EXPECT_EQ(m.size(), 3u);
}

TEST(Model, OneSampleFewSamplesDuplicatesAndConstantDimensions) {
  Options o;
  o.state_dim = 3;
  o.output_dim = 2;
  o.num_components = 3;
  Model m(o);
  const double x[3] = {1, 2, 3}, y[2] = {0.5, -0.25};
  ASSERT_EQ(m.insert(x, y), Status::kOk);
  Prediction p;
  ASSERT_EQ(m.predict(x, p), Status::kOk);
  EXPECT_NEAR(p.mean[0], 0.5, 1e-12);
  EXPECT_NEAR(p.mean[1], -0.25, 1e-12);
  EXPECT_EQ(p.framings[0].neighbors, 1);
  for (int i = 0; i < 99; ++i) ASSERT_EQ(m.insert(x, y), Status::kOk);  // 100 duplicates
  ASSERT_EQ(m.predict(x, p), Status::kOk);
  EXPECT_NEAR(p.mean[0], 0.5, 1e-12);
  EXPECT_NEAR(p.mean[1], -0.25, 1e-12);
  for (double c : p.covariance) EXPECT_TRUE(std::isfinite(c));
  // constant dimension 2, a few distinct samples (< N)
  Model m2(o);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 7; ++i) {
    const double xi[3] = {g(rng), g(rng), 5.0}, yi[2] = {g(rng), g(rng)};
    ASSERT_EQ(m2.insert(xi, yi), Status::kOk);
  }
  const double q[3] = {0.1, 0.2, 5.0};
  ASSERT_EQ(m2.predict(q, p), Status::kOk);
  EXPECT_EQ(p.framings[0].neighbors, 7);
  EXPECT_TRUE(std::isfinite(p.mean[0]) && std::isfinite(p.mean[1]));
  const double far[3] = {1e6, -1e6, 1e6};
  ASSERT_EQ(m2.predict(far, p), Status::kOk);
  EXPECT_TRUE(std::isfinite(p.mean[0]) && std::isfinite(p.mean[1]));
}

// y = sin(x0) * x1 + noise: nonlinear, 2-D input, 1-D output.
void fill_nonlinear(Model& m, int n, std::uint64_t seed, std::vector<double>* xs = nullptr,
                    std::vector<double>* ys = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::normal_distribution<double> g(0.0, 0.05);
  for (int i = 0; i < n; ++i) {
    const double x[2] = {u(rng), u(rng)};
    const double y = std::sin(x[0]) * x[1] + g(rng);
    ASSERT_EQ(m.insert(x, &y), Status::kOk);
    if (xs) xs->insert(xs->end(), x, x + 2);
    if (ys) ys->push_back(y);
  }
}

TEST(Model, LocalWithAllSamplesEqualsGlobalGmr) {
  Options o;
  o.state_dim = 2;
  o.output_dim = 1;
  o.num_neighbors = 400;
  o.num_components = 3;
  o.warm_start = false;
  Model m(o);
  std::vector<double> xs, ys;
  fill_nonlinear(m, 300, 1, &xs, &ys);
  // Global reference: standardize everything, EM over all samples in stored order, GMR.
  double mean[3], sd[3];
  m.statistics(mean, sd);
  const int n = 300, d = 3;
  std::vector<double> z(static_cast<std::size_t>(d * n));
  double scale[3];
  for (int k = 0; k < d; ++k) scale[k] = ilogmr::standardization_scale(mean[k], sd[k] * sd[k]);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k)
      z[static_cast<std::size_t>(d * i + k)] = (xs[static_cast<std::size_t>(2 * i + k)] - mean[k]) / scale[k];
    z[static_cast<std::size_t>(d * i + 2)] = (ys[static_cast<std::size_t>(i)] - mean[2]) / scale[2];
  }
  ilogmr::EmWorkspace ws(d, n, 3);
  ilogmr::Gmm g;
  ilogmr::EmOptions eo;
  eo.max_iterations = o.em_max_iterations;
  eo.max_iterations_warm = o.em_max_iterations_warm;
  eo.tolerance = o.em_tolerance;
  eo.kmeans_iterations = o.kmeans_iterations;
  eo.regularization = o.covariance_regularization;
  eo.seed = o.seed;
  ASSERT_TRUE(ilogmr::fit_gmm(ilogmr::ConstMatrixMap(z.data(), d, n), 3, eo, false, g, ws).ok);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int t = 0; t < 20; ++t) {
    const double q[2] = {u(rng), u(rng)};
    const double zq[2] = {(q[0] - mean[0]) / scale[0], (q[1] - mean[1]) / scale[1]};
    double zm, zc;
    ASSERT_TRUE(ilogmr::gmr_predict(g, 2, 1, zq, &zm, &zc));
    Prediction p;
    ASSERT_EQ(m.predict(q, p), Status::kOk);
    EXPECT_EQ(p.framings[0].neighbors, 300);
    EXPECT_NEAR(p.mean[0], mean[2] + scale[2] * zm, 1e-9);
    EXPECT_NEAR(p.covariance[0], scale[2] * scale[2] * zc, 1e-9);
    EXPECT_EQ(p.framings[0].weight, 1.0);
  }
}

// Each framing's prediction and E_f equal the GMR of the mixture's marginal over [conditioned
// dims, y], the mixture fitted on all dimensions of the local set in the row order [conditioned
// dims, other state dims, y]; with kAllDims, the plain GMR on all dims (E_f only with several framings).
// perms[f]: the expected row order of framing f's local matrix; dxs[f]: its conditioned dims.
void check_conditioning(ilogmr::Conditioning conditioning, const std::vector<std::vector<int>>& framings,
                        const std::vector<std::vector<int>>& perms, const std::vector<int>& dxs) {
  Options o;
  o.state_dim = 3;
  o.output_dim = 2;
  o.num_neighbors = 400;
  o.num_components = 2;
  o.framings = framings;
  o.warm_start = false;
  o.conditioning = conditioning;
  Model m(o);
  const int n = 300, sd = 3, od = 2, jd = 5;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::normal_distribution<double> g(0.0, 0.05);
  std::vector<double> rows;
  for (int i = 0; i < n; ++i) {
    const double x[3] = {u(rng), u(rng), u(rng)};
    const double y[2] = {std::sin(x[0]) * x[1] + 2.0 + g(rng), std::cos(x[2]) - x[0] + g(rng)};
    ASSERT_EQ(m.insert(x, y), Status::kOk);
    rows.insert(rows.end(), x, x + 3);
    rows.insert(rows.end(), y, y + 2);
  }
  double mean[5], sdev[5], scale[5];
  m.statistics(mean, sdev);
  for (int k = 0; k < jd; ++k) scale[k] = ilogmr::standardization_scale(mean[k], sdev[k] * sdev[k]);
  double rms2 = 0.0;
  for (int i = sd; i < jd; ++i) rms2 += scale[i] * scale[i] + mean[i] * mean[i];
  ilogmr::EmOptions eo;
  eo.max_iterations = o.em_max_iterations;
  eo.tolerance = o.em_tolerance;
  eo.kmeans_iterations = o.kmeans_iterations;
  eo.regularization = o.covariance_regularization;
  eo.seed = o.seed;
  const double q[3] = {0.4, -1.1, 0.9};
  Prediction p;
  ASSERT_EQ(m.predict(q, p), Status::kOk);
  for (int f = 0; f < static_cast<int>(framings.size()); ++f) {
    const std::vector<int>& perm = perms[static_cast<std::size_t>(f)];
    const int dx = dxs[static_cast<std::size_t>(f)];
    Eigen::MatrixXd z(jd, n);
    for (int j = 0; j < n; ++j)
      for (int r = 0; r < jd; ++r)
        z(r, j) = (rows[static_cast<std::size_t>(jd * j + perm[r])] - mean[perm[r]]) / scale[perm[r]];
    ilogmr::EmWorkspace ws(jd, n, 2);
    ilogmr::Gmm full;
    ASSERT_TRUE(ilogmr::fit_gmm(ilogmr::ConstMatrixMap(z.data(), jd, n), 2, eo, false, full, ws).ok);
    // The marginal over [x_f, y]: blocks of the means and covariances, factorized afresh.
    std::vector<int> keep;
    for (int r = 0; r < dx; ++r) keep.push_back(r);
    keep.push_back(3);
    keep.push_back(4);
    ilogmr::Gmm mg;
    const int dm = static_cast<int>(keep.size());
    mg.resize(dm, 2);
    for (int k = 0; k < 2; ++k) {
      const auto c = static_cast<std::size_t>(k);
      mg.active[c] = full.active[c];
      mg.weight[c] = full.weight[c];
      if (!mg.active[c]) continue;
      for (int i = 0; i < dm; ++i) {
        mg.mean[c][i] = full.mean[c][keep[static_cast<std::size_t>(i)]];
        for (int j = 0; j < dm; ++j)
          mg.cov[c](i, j) = full.cov[c](keep[static_cast<std::size_t>(i)], keep[static_cast<std::size_t>(j)]);
      }
      ASSERT_TRUE(mg.factorize(k, 0.0));
    }
    mg.valid = true;
    double zq[3];
    for (int r = 0; r < dx; ++r) zq[r] = (q[perm[r]] - mean[perm[r]]) / scale[perm[r]];
    double zm[2];
    ASSERT_TRUE(ilogmr::gmr_predict(mg, dx, od, zq, zm, nullptr));
    const auto& fr = p.framings[static_cast<std::size_t>(f)];
    EXPECT_EQ(fr.neighbors, n);
    for (int i = 0; i < od; ++i)
      EXPECT_NEAR(fr.prediction[static_cast<std::size_t>(i)], mean[sd + i] + scale[sd + i] * zm[i], 1e-8);
    // E_f: the same marginal GMR at every second local point (in row order) against its output.
    Eigen::MatrixXd all(od, n);
    ilogmr::GmrWorkspace gws(jd, n, 2);
    ASSERT_TRUE(ilogmr::gmr_predict_batch(mg, dx, od, z, ilogmr::MatrixMap(all.data(), od, n), gws));
    const int h = (n + 1) / 2;
    Eigen::MatrixXd pred(od, h), targ(od, h);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < od; ++i) {
        pred(i, j) = mean[sd + i] + scale[sd + i] * all(i, 2 * j);
        targ(i, j) = rows[static_cast<std::size_t>(jd * 2 * j + sd + i)];
      }
    const double e =
        ilogmr::mean_angle_error(ilogmr::ConstMatrixMap(pred.data(), od, h), ilogmr::ConstMatrixMap(targ.data(), od, h),
                                 1e-3 * std::sqrt(rms2), nullptr);
    if (framings.size() > 1)
      EXPECT_NEAR(fr.error, e, 1e-9);
    else
      EXPECT_EQ(fr.error, -1.0) << "a lone framing's E_f is not computed";
  }
}

TEST(Model, AllDimsConditioningIsThePlainGmr) {
  check_conditioning(ilogmr::Conditioning::kAllDims, {{2, 0}, {1}}, {{0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}}, {3, 3});
}
TEST(Model, FramingOwnDimsConditioningLeavesOutTheSharedDims) {
  // dim 2 is in every framing: it selects neighbours but is not an input of either GMR
  check_conditioning(ilogmr::Conditioning::kFramingOwnDims, {{0, 2}, {1, 2}}, {{0, 1, 2, 3, 4}, {1, 0, 2, 3, 4}},
                     {1, 1});
  // nothing shared: each GMR conditions on all its framing's dimensions (the marginal over [x_f, y])
  check_conditioning(ilogmr::Conditioning::kFramingOwnDims, {{2, 0}, {1}}, {{2, 0, 1, 3, 4}, {1, 0, 2, 3, 4}}, {2, 1});
  // a lone framing keeps all its dimensions (SARCOS, the fig.-11 baseline): here a framing over 2 of the 3
  check_conditioning(ilogmr::Conditioning::kFramingOwnDims, {{2, 0}}, {{2, 0, 1, 3, 4}}, {2});
  check_conditioning(ilogmr::Conditioning::kFramingOwnDims, {{0, 1, 2}}, {{0, 1, 2, 3, 4}}, {3});
}

TEST(Model, LocalModelsFitANonlinearFunction) {
  Options o;
  o.state_dim = 2;
  o.output_dim = 1;
  o.num_neighbors = 60;
  Model m(o);
  fill_nonlinear(m, 3000, 5);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  double se = 0.0, sv = 0.0;
  for (int t = 0; t < 200; ++t) {
    const double q[2] = {u(rng), u(rng)};
    const double truth = std::sin(q[0]) * q[1];
    Prediction p;
    ASSERT_EQ(m.predict(q, p), Status::kOk);
    se += (p.mean[0] - truth) * (p.mean[0] - truth);
    sv += truth * truth;
  }
  EXPECT_LT(se / sv, 0.01) << "nMSE";
}

TEST(Model, NewSamplesAreUsedByTheNextQuery) {
  Options o;
  o.state_dim = 1;
  o.output_dim = 1;
  o.num_neighbors = 5;
  o.num_components = 1;
  Model m(o);
  for (int i = 0; i < 100; ++i) {
    const double x = i, y = 1.0;
    m.insert(&x, &y);
  }
  const double q = 500.0;
  Prediction p;
  ASSERT_EQ(m.predict(&q, p), Status::kOk);
  EXPECT_NEAR(p.mean[0], 1.0, 1e-6);
  for (int i = 0; i < 5; ++i) {
    const double x = 500.0 + 0.01 * i, y = -3.0;
    m.insert(&x, &y);
  }
  ASSERT_EQ(m.predict(&q, p), Status::kOk);
  EXPECT_NEAR(p.mean[0], -3.0, 1e-6);
  EXPECT_EQ(p.store_size, 105u);
}

// The paper's S-shape example: the same shape drawn from different starts. State
// [hand - start (2), hand (2)]; framing 0 = hand-start (consistent), framing 1 = hand.
struct SShape {
  static void point(double s, double* p) {
    p[0] = 0.3 * std::sin(2.0 * M_PI * s);
    p[1] = -0.6 * s;
  }
  static void velocity(double s, double* v) {
    v[0] = 0.3 * 2.0 * M_PI * std::cos(2.0 * M_PI * s);
    v[1] = -0.6;
  }
};

struct SShapeScore {
  int wins = 0;
  double w0 = 0.0, blended_err = 0.0, f0_err = 0.0, f1_err = 0.0;
};

// Five S demonstrations from random starts (the paper's task 2), N = 200, M = 2; 40 queries
// on the S from new starts. The ridge is small here (the S's local slopes matter).
SShapeScore score_s_shape(ilogmr::Conditioning conditioning, double power = 1.0) {
  SShapeScore sc;
  Options o;
  o.state_dim = 4;
  o.output_dim = 2;
  o.num_neighbors = 200;
  o.num_components = 2;
  o.framings = {{0, 1}, {2, 3}};
  o.covariance_regularization = 1e-3;
  o.conditioning = conditioning;
  o.framing_weight_power = power;
  o.framing_error_memory = 0;  // independent queries, not an episode: each weight from its own E_f
  Model m(o);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  std::normal_distribution<double> jitter(0.0, 0.0005), vnoise(0.0, 0.005);
  for (int demo = 0; demo < 5; ++demo) {
    const double start[2] = {u(rng), u(rng)};
    for (int i = 0; i < 200; ++i) {
      const double s = i / 199.0;
      double p[2], v[2];
      SShape::point(s, p);
      SShape::velocity(s, v);
      const double hand[2] = {start[0] + p[0] + jitter(rng), start[1] + p[1] + jitter(rng)};
      const double x[4] = {hand[0] - start[0], hand[1] - start[1], hand[0], hand[1]};
      const double y[2] = {v[0] + vnoise(rng), v[1] + vnoise(rng)};
      EXPECT_EQ(m.insert(x, y), Status::kOk);
    }
  }
  auto angle = [](const double* a, const double* b) {
    const double c = (a[0] * b[0] + a[1] * b[1]) / std::hypot(a[0], a[1]) / std::hypot(b[0], b[1]);
    return std::acos(std::clamp(c, -1.0, 1.0));
  };
  const int total = 40;
  std::uniform_real_distribution<double> phase(0.05, 0.95);
  for (int t = 0; t < total; ++t) {
    const double start[2] = {u(rng), u(rng)};
    const double s = phase(rng);
    double p[2], v[2];
    SShape::point(s, p);
    SShape::velocity(s, v);
    const double x[4] = {p[0], p[1], start[0] + p[0], start[1] + p[1]};
    Prediction pr;
    EXPECT_EQ(m.predict(x, pr), Status::kOk);
    EXPECT_EQ(pr.num_framings, 2);
    EXPECT_TRUE(pr.framings[0].ok && pr.framings[1].ok);
    EXPECT_NEAR(pr.framings[0].weight + pr.framings[1].weight, 1.0, 1e-12);
    EXPECT_GE(pr.framings[0].error, 0.0);
    // the weights follow the paper's formula (raised to Options::framing_weight_power) from the reported errors
    const double r = std::pow((0.001 + pr.framings[1].error) / (0.001 + pr.framings[0].error), power);
    EXPECT_NEAR(pr.framings[0].weight / pr.framings[1].weight, r, 1e-9 * r);
    sc.wins += pr.framings[0].weight > pr.framings[1].weight;
    sc.w0 += pr.framings[0].weight / total;
    sc.blended_err += angle(pr.mean.data(), v) / total;
    sc.f0_err += angle(pr.framings[0].prediction.data(), v) / total;
    sc.f1_err += angle(pr.framings[1].prediction.data(), v) / total;
  }
  std::printf(
      "conditioning %s: hand-start framing wins %d/%d, mean weight %.3f; angle error [rad] blended %.4f, "
      "hand-start %.4f, hand-robot %.4f\n",
      conditioning == ilogmr::Conditioning::kFramingOwnDims ? "own" : "all", sc.wins, total, sc.w0, sc.blended_err,
      sc.f0_err, sc.f1_err);
  return sc;
}

TEST(Model, FramingWeightsPickTheConsistentFraming) {
  // Default conditioning: each framing's GMR (and its E_f) conditions on its own dimensions (here
  // all of them: the framings share none), so the hand-robot framing, in which the
  // demonstrations disagree, gets a large E_f.
  const SShapeScore fd = score_s_shape(ilogmr::Conditioning::kFramingOwnDims);
  EXPECT_EQ(fd.wins, 40) << "hand-start framing weighted highest at every query";
  EXPECT_GT(fd.w0, 0.85);
  EXPECT_LT(fd.f0_err, fd.f1_err) << "the consistent framing predicts better";
  EXPECT_GT(fd.f1_err, 0.3) << "conditioned on the hand alone, the S from other starts disagrees";
  EXPECT_LT(fd.blended_err, 0.06);
  // Conditioning on all dimensions (paper-literal): each framing regresses its own
  // neighbourhood well, so the weights hardly discriminate (the reason for the default).
  const SShapeScore ad = score_s_shape(ilogmr::Conditioning::kAllDims);
  EXPECT_LT(ad.w0, 0.7);
  EXPECT_GT(fd.w0, ad.w0 + 0.2);
  // A power > 1 (default 2) sharpens the same errors: the consistent framing gets even more weight.
  const SShapeScore p3 = score_s_shape(ilogmr::Conditioning::kFramingOwnDims, 2.0);
  EXPECT_EQ(p3.wins, 40);
  EXPECT_GT(p3.w0, fd.w0);
  EXPECT_LE(p3.blended_err, fd.blended_err + 1e-3);
}

void fill_random(Model& m, int n, std::uint64_t seed) {
  const int sd = m.options().state_dim, od = m.options().output_dim;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(static_cast<std::size_t>(sd)), y(static_cast<std::size_t>(od));
  for (int i = 0; i < n; ++i) {
    for (auto& v : x) v = g(rng);
    for (int k = 0; k < od; ++k)
      y[static_cast<std::size_t>(k)] = std::sin(x[static_cast<std::size_t>(k % sd)]) + 0.1 * g(rng);
    ASSERT_EQ(m.insert(x.data(), y.data()), Status::kOk);
  }
}

// Options::framing_weight_power 0 (ilogmr-sarcos's input-group framings): kMaxFramings framings
// weigh the same, E_f is not computed, and the blend is the plain mean of the framings' own
// predictions; at power 2 the same framings weigh differently.
TEST(Model, PowerZeroBlendsEveryFramingEqually) {
  Options o = eight_by_two();
  o.framings = {{0}, {1, 2}, {3, 4, 5}, {6, 7}, {0, 7}, {1, 3, 5}, {2, 4, 6}, {0, 1, 2, 3, 4, 5, 6, 7}};
  ASSERT_EQ(static_cast<int>(o.framings.size()), ilogmr::kMaxFramings);
  o.num_components = 1;
  o.warm_start = false;
  o.framing_error_memory = 0;
  for (double power : {0.0, 2.0}) {
    o.framing_weight_power = power;
    Model m(o);
    fill_random(m, 1500, 21);
    const double x[8] = {0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.0, 0.6};
    Prediction p, single;
    ASSERT_EQ(m.predict(x, p), Status::kOk);
    ASSERT_EQ(p.num_framings, ilogmr::kMaxFramings);
    double mean0 = 0.0, wmin = 1.0, wmax = 0.0;
    for (int f = 0; f < ilogmr::kMaxFramings; ++f) {
      const auto& fr = p.framings[static_cast<std::size_t>(f)];
      ASSERT_EQ(m.predict_single_framing(x, f, single), Status::kOk);
      EXPECT_EQ(single.mean[0], fr.prediction[0]);
      mean0 += fr.prediction[0] / ilogmr::kMaxFramings;
      wmin = std::min(wmin, fr.weight);
      wmax = std::max(wmax, fr.weight);
      if (power == 0.0) {
        EXPECT_EQ(fr.error, -1.0) << "E_f is not computed at power 0";
      }
    }
    if (power == 0.0) {
      EXPECT_DOUBLE_EQ(wmin, 1.0 / ilogmr::kMaxFramings);
      EXPECT_DOUBLE_EQ(wmax, 1.0 / ilogmr::kMaxFramings);
      EXPECT_NEAR(p.mean[0], mean0, 1e-12);
    } else {
      EXPECT_GT(wmax, 1.5 * wmin) << "at power 2 the framings' E_f set their weights";
    }
  }
}

TEST(Model, SameInputGivesBitIdenticalOutput) {
  Options o = eight_by_two();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  o.num_components = 3;
  o.brute_force_tail = 300;
  for (bool warm : {true, false}) {
    o.warm_start = warm;
    Model a(o), b(o);
    fill_random(a, 2000, 9);
    fill_random(b, 2000, 9);
    std::mt19937_64 rng(10);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int t = 0; t < 30; ++t) {
      double x[8];
      for (double& v : x) v = g(rng);
      Prediction pa, pb, pa2;
      ASSERT_EQ(a.predict(x, pa), Status::kOk);
      ASSERT_EQ(b.predict(x, pb), Status::kOk);
      EXPECT_EQ(std::memcmp(pa.mean.data(), pb.mean.data(), sizeof(pa.mean)), 0);
      EXPECT_EQ(std::memcmp(pa.covariance.data(), pb.covariance.data(), sizeof(pa.covariance)), 0);
      for (int f = 0; f < 3; ++f) {
        EXPECT_EQ(pa.framings[static_cast<std::size_t>(f)].weight, pb.framings[static_cast<std::size_t>(f)].weight);
        EXPECT_EQ(pa.framings[static_cast<std::size_t>(f)].error, pb.framings[static_cast<std::size_t>(f)].error);
      }
      if (!warm) {  // without warm start, the same query on a reset model (no E_f memory) repeats exactly
        a.reset_warm_start();
        ASSERT_EQ(a.predict(x, pa2), Status::kOk);
        EXPECT_EQ(std::memcmp(pa.mean.data(), pa2.mean.data(), sizeof(pa.mean)), 0);
        a.reset_warm_start();
        b.reset_warm_start();
      }
    }
  }
}

// The controller's start-up warm-up (Controller::warm_up): a throwaway prediction followed by
// reset_warm_start leaves no trace, so every later answer equals a fresh model's bit for bit.
// Without the reset the same throwaway prediction would change them (warm mixtures, E_f memory).
TEST(Model, AThrowawayPredictionThenAResetLeavesNoTrace) {
  Options o = eight_by_two();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  o.num_components = 3;
  o.num_neighbors = 150;
  Model warmed(o), fresh(o), kept(o);
  for (Model* m : {&warmed, &fresh, &kept}) fill_random(*m, 1500, 31);
  double far[8];
  ASSERT_TRUE(warmed.sample(warmed.size() - 1, far, nullptr));
  Prediction p;
  ASSERT_EQ(warmed.predict(far, p), Status::kOk);
  warmed.reset_warm_start();
  ASSERT_EQ(kept.predict(far, p), Status::kOk);  // the same throwaway prediction, not forgotten
  std::mt19937_64 rng(32);
  std::normal_distribution<double> g(0.0, 1.0);
  double x[8];
  for (double& v : x) v = g(rng);
  int kept_differs = 0;
  for (int t = 0; t < 20; ++t) {
    for (double& v : x) v += 0.02 * g(rng);
    Prediction pw, pf, pk;
    ASSERT_EQ(warmed.predict(x, pw), Status::kOk);
    ASSERT_EQ(fresh.predict(x, pf), Status::kOk);
    ASSERT_EQ(kept.predict(x, pk), Status::kOk);
    EXPECT_EQ(std::memcmp(pw.mean.data(), pf.mean.data(), sizeof(pw.mean)), 0) << "step " << t;
    EXPECT_EQ(std::memcmp(pw.covariance.data(), pf.covariance.data(), sizeof(pw.covariance)), 0) << "step " << t;
    kept_differs += std::memcmp(pk.mean.data(), pf.mean.data(), sizeof(pk.mean)) != 0;
  }
  EXPECT_GT(kept_differs, 0) << "the throwaway prediction, not forgotten, changes later answers";
}

// The search's bound from the previous call (the triangle inequality from the previous query with
// unchanged statistics, else the distances to the previous rows) only speeds it up: along a path of
// small steps, with samples inserted now and then, every prediction equals a fresh model's.
TEST(Model, PreviousQueryBoundsDoNotChangeTheLocalSets) {
  Options o = eight_by_two();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  o.num_neighbors = 100;
  o.warm_start = false;
  o.framing_error_memory = 0;
  o.brute_force_tail = 300;
  Model a(o);
  fill_random(a, 1500, 21);
  std::vector<std::array<double, 10>> extra;
  std::mt19937_64 rng(22);
  std::normal_distribution<double> g(0.0, 1.0);
  double x[8];
  for (double& v : x) v = g(rng);
  for (int t = 0; t < 24; ++t) {
    for (double& v : x) v += (t % 8 == 7 ? 1.0 : 0.02) * g(rng);  // mostly small steps, a jump now and then
    if (t % 5 == 4) {                                             // a new sample near the path: the statistics change
      std::array<double, 10> s{};
      for (int d = 0; d < 8; ++d) s[static_cast<std::size_t>(d)] = x[d] + 0.01 * g(rng);
      s[8] = g(rng);
      s[9] = g(rng);
      ASSERT_EQ(a.insert(s.data(), s.data() + 8), Status::kOk);
      extra.push_back(s);
    }
    Model b(o);
    fill_random(b, 1500, 21);
    for (const auto& s : extra) ASSERT_EQ(b.insert(s.data(), s.data() + 8), Status::kOk);
    Prediction pa, pb;
    ASSERT_EQ(a.predict(x, pa), Status::kOk);
    ASSERT_EQ(b.predict(x, pb), Status::kOk);
    EXPECT_EQ(std::memcmp(pa.mean.data(), pb.mean.data(), sizeof(pa.mean)), 0) << "step " << t;
    for (int f = 0; f < 3; ++f)
      EXPECT_EQ(pa.framings[static_cast<std::size_t>(f)].error, pb.framings[static_cast<std::size_t>(f)].error);
  }
}

TEST(Model, ErrorMemoryWeightsFollowTheRunningMeanOfTheErrors) {
  // Options::framing_error_memory changes the weights only: the per-prediction E_f (and every
  // framing's prediction) are those of a model without memory, bit for bit; the weights follow
  // the running mean of E_f (cumulative for the first K predictions, then exponential with 1/K);
  // reset_warm_start forgets it; a memory of 1 is the paper's per-prediction weight.
  Options o = eight_by_two();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  o.framing_error_memory = 0;
  Options om = o, o1 = o;
  constexpr int kMemory = 5;
  om.framing_error_memory = kMemory;
  o1.framing_error_memory = 1;
  Model plain(o), mem(om), one(o1);
  fill_random(plain, 2000, 21);
  fill_random(mem, 2000, 21);
  fill_random(one, 2000, 21);
  std::mt19937_64 rng(22);
  std::normal_distribution<double> g(0.0, 0.05);
  double x[8] = {0.1, -0.2, 0.3, 0.0, -0.1, 0.2, 0.4, -0.3};
  std::array<double, 3> running{};
  int differing = 0;
  for (int episode = 0; episode < 2; ++episode) {
    plain.reset_warm_start();
    mem.reset_warm_start();
    one.reset_warm_start();
    for (int t = 0; t < 3 * kMemory; ++t) {
      for (double& v : x) v += g(rng);  // a trajectory: each query near the previous one
      Prediction pp, pm, p1;
      ASSERT_EQ(plain.predict(x, pp), Status::kOk);
      ASSERT_EQ(mem.predict(x, pm), Status::kOk);
      ASSERT_EQ(one.predict(x, p1), Status::kOk);
      const int n = std::min(t + 1, kMemory);
      std::array<double, 3> w{};
      double sum = 0.0;
      for (std::size_t f = 0; f < 3; ++f) {
        ASSERT_EQ(pm.framings[f].error, pp.framings[f].error);
        ASSERT_EQ(pm.framings[f].prediction[0], pp.framings[f].prediction[0]);
        EXPECT_EQ(p1.framings[f].weight, pp.framings[f].weight);
        running[f] = t == 0 ? pp.framings[f].error : running[f] + (pp.framings[f].error - running[f]) / n;
        w[f] = ilogmr::framing_weight(running[f], o.framing_error_floor, o.framing_weight_power);
        sum += w[f];
      }
      for (std::size_t f = 0; f < 3; ++f) {
        EXPECT_NEAR(pm.framings[f].weight, w[f] / sum, 1e-12) << "episode " << episode << " t " << t << " f " << f;
        differing += std::fabs(pm.framings[f].weight - pp.framings[f].weight) > 1e-6;
      }
      if (t == 0) {  // a new episode starts from its own first E_f
        for (std::size_t f = 0; f < 3; ++f) EXPECT_EQ(pm.framings[f].weight, pp.framings[f].weight);
      }
    }
  }
  EXPECT_GT(differing, 10);  // the memory did change the weights
}

TEST(Model, TreeRebuildsDoNotChangeResults) {
  // The same data with a tree rebuilt at different moments gives the same neighbours and output.
  Options o;
  o.state_dim = 3;
  o.output_dim = 1;
  o.num_neighbors = 40;
  o.warm_start = false;
  Options o2 = o;
  o.brute_force_tail = 0;        // a tree after every sample
  o2.brute_force_tail = 100000;  // brute force only
  Model a(o), b(o2);
  fill_random(a, 1500, 4);
  fill_random(b, 1500, 4);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int t = 0; t < 20; ++t) {
    double x[3] = {g(rng), g(rng), g(rng)};
    Prediction pa, pb;
    ASSERT_EQ(a.predict(x, pa), Status::kOk);
    ASSERT_EQ(b.predict(x, pb), Status::kOk);
    EXPECT_EQ(pa.mean[0], pb.mean[0]);
  }
}

TEST(Model, PredictSingleFramingFillsOnlyThatFraming) {
  Options o = eight_by_two();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  Model m(o);
  fill_random(m, 500, 3);
  double x[8] = {};
  Prediction p, all;
  ASSERT_EQ(m.predict_single_framing(x, 1, p), Status::kOk);
  EXPECT_FALSE(p.framings[0].ok);
  EXPECT_TRUE(p.framings[1].ok);
  EXPECT_FALSE(p.framings[2].ok);
  EXPECT_EQ(p.framings[1].weight, 1.0);
  EXPECT_EQ(p.mean[0], p.framings[1].prediction[0]);
  m.reset_warm_start();
  ASSERT_EQ(m.predict(x, all), Status::kOk);
  EXPECT_EQ(m.predict_single_framing(x, 3, p), Status::kInvalidInput);
}

// Brute-force kNN in standardized units over the first n stored samples (two-pass statistics).
std::vector<std::size_t> reference_knn(const Model& m, std::size_t n, const double* q, const std::vector<int>& dims,
                                       int k) {
  const int sd = m.options().state_dim;
  std::vector<std::vector<double>> xs(n, std::vector<double>(static_cast<std::size_t>(sd)));
  for (std::size_t i = 0; i < n; ++i) m.sample(i, xs[i].data(), nullptr);
  std::vector<double> w(dims.size());
  for (std::size_t j = 0; j < dims.size(); ++j) {
    double mu = 0.0, v = 0.0;
    for (std::size_t i = 0; i < n; ++i) mu += xs[i][static_cast<std::size_t>(dims[j])];
    mu /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) v += std::pow(xs[i][static_cast<std::size_t>(dims[j])] - mu, 2);
    v /= static_cast<double>(n);
    const double s = ilogmr::standardization_scale(mu, v);
    w[j] = 1.0 / (s * s);
  }
  std::vector<std::pair<double, std::size_t>> all;
  for (std::size_t i = 0; i < n; ++i) {
    double d = 0.0;
    for (std::size_t j = 0; j < dims.size(); ++j)
      d += w[j] * std::pow(q[dims[j]] - xs[i][static_cast<std::size_t>(dims[j])], 2);
    all.emplace_back(d, i);
  }
  std::sort(all.begin(), all.end());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < std::min<std::size_t>(n, static_cast<std::size_t>(k)); ++i) out.push_back(all[i].second);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Model, ConcurrentInsertAndPredictMatchBruteForceOnTheVisiblePrefix) {
  Options o;
  o.state_dim = 4;
  o.output_dim = 2;
  o.num_neighbors = 50;
  o.num_components = 2;
  o.framings = {{0, 1}, {2, 3}, {0, 3}};
  o.brute_force_tail = 200;
  Model m(o);
  std::atomic<bool> done{false};
  const int total = 12000;
  std::thread writer([&] {
    std::mt19937_64 rng(77);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < total; ++i) {
      // the statistics drift as samples arrive: scales and offsets grow with i
      const double s = 1.0 + i / 3000.0;
      const double x[4] = {s * g(rng) + i * 1e-4, g(rng), 3.0 * s * g(rng), g(rng) - 1.0};
      const double y[2] = {std::sin(x[0]), std::cos(x[1])};
      if (m.insert(x, y) != Status::kOk) std::abort();
    }
    done = true;
  });
  std::mt19937_64 rng(78);
  std::normal_distribution<double> g(0.0, 1.0);
  int checks = 0, predicts = 0;
  while (!done.load() || checks < 20) {
    const double q[4] = {g(rng), g(rng), 2.0 * g(rng), g(rng)};
    const int f = checks % 3;
    std::size_t idx[50], visible = 0;
    double d2[50];
    const int cnt = m.neighbors(q, f, idx, d2, 50, &visible);
    if (visible == 0) continue;
    ASSERT_EQ(cnt, static_cast<int>(std::min<std::size_t>(50, visible)));
    std::vector<std::size_t> got(idx, idx + cnt);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, reference_knn(m, visible, q, m.framings()[static_cast<std::size_t>(f)], 50))
        << "visible " << visible;
    ++checks;
    for (int r = 0; r < 5; ++r) {
      Prediction p;
      ASSERT_EQ(m.predict(q, p), Status::kOk);
      ASSERT_TRUE(std::isfinite(p.mean[0]) && std::isfinite(p.mean[1]));
      ASSERT_GE(p.store_size, visible);
      ++predicts;
    }
  }
  writer.join();
  EXPECT_EQ(m.size(), static_cast<std::size_t>(total));
  EXPECT_GT(checks, 20);
  EXPECT_GT(predicts, 100);
}

// Goal consistency (Options::goal_consistency). Two framings over a 4-D state, framing A = dims
// {0, 1}, framing B = dims {2, 3}; six demonstrations that all end at the same point in A's
// coordinates and at spread points in B's (B's coordinates are A's plus a per-demonstration offset).
struct GoalScene {
  std::vector<std::vector<double>> xs, ys;  // per demonstration: n x 4 states, n x 2 outputs
  static constexpr int kSteps = 60;
  GoalScene() {
    for (int d = 0; d < 6; ++d) {
      const double ox = 0.3 * std::cos(d), oy = 0.3 * std::sin(d);  // B's offset of this demonstration
      const double sx = 1.0 + 0.05 * d, sy = -0.5 + 0.1 * d;        // start in A
      std::vector<double> x, y;
      for (int k = 0; k < kSteps; ++k) {
        const double t = k / (kSteps - 1.0);
        const double ax = sx * (1 - t), ay = sy * (1 - t);  // a straight line to A's origin
        x.insert(x.end(), {ax, ay, ax + ox, ay + oy});
        y.insert(y.end(), {-sx, -sy});
      }
      xs.push_back(x);
      ys.push_back(y);
    }
  }
  Options options(bool goal) const {
    Options o;
    o.state_dim = 4;
    o.output_dim = 2;
    o.framings = {{0, 1}, {2, 3}};
    o.num_neighbors = 120;
    o.goal_consistency = goal;
    return o;
  }
  void teach(Model& m, bool ids) const {
    for (std::size_t d = 0; d < xs.size(); ++d)
      ASSERT_EQ(m.insert_batch(xs[d].data(), ys[d].data(), kSteps, nullptr, ids ? 100 + std::int64_t(d) : 0),
                Status::kOk);
  }
};

TEST(ModelGoal, OneDemonstrationIdChangesNothing) {
  const GoalScene g;
  Model on(g.options(true)), off(g.options(false));
  g.teach(on, false);
  g.teach(off, true);  // ids given, factor off
  const double q[4] = {0.4, -0.1, 0.5, 0.1};
  Prediction a, b;
  ASSERT_EQ(on.predict(q, a), Status::kOk);
  ASSERT_EQ(off.predict(q, b), Status::kOk);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(a.mean[i], b.mean[i]);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(a.framings[f].weight, b.framings[f].weight);
    EXPECT_EQ(a.framings[f].goal_spread, -1.0) << "a single demonstration: no goal evidence";
    EXPECT_EQ(b.framings[f].goal_spread, -1.0) << "factor off";
  }
}

TEST(ModelGoal, SpreadMatchesAReferenceAndScalesTheWeights) {
  const GoalScene g;
  Model on(g.options(true)), off(g.options(false));
  g.teach(on, true);
  g.teach(off, true);
  const double q[4] = {0.4, -0.1, 0.5, 0.1};
  Prediction a, b;
  ASSERT_EQ(on.predict(q, a), Status::kOk);
  ASSERT_EQ(off.predict(q, b), Status::kOk);
  std::array<double, 6> mean{}, sd{};
  on.statistics(mean.data(), sd.data());
  // Reference: the local rows of both framings pooled (a row in both counts twice), their
  // demonstrations' last samples, the spread of those goals in each framing's coordinates, in one
  // unit for both framings (the RMS standard deviation of their conditioning dimensions, here all 4).
  const double unit = std::sqrt((sd[0] * sd[0] + sd[1] * sd[1] + sd[2] * sd[2] + sd[3] * sd[3]) / 4);
  for (int i = 0; i < 4; ++i)  // the scene tells the common unit from each dimension's own scale
    EXPECT_GT(std::abs(sd[i] / unit - 1.0), 0.05) << "dimension " << i;
  std::vector<std::size_t> pooled, own_b;
  for (int f = 0; f < 2; ++f) {
    std::vector<std::size_t> rows(120);
    ASSERT_EQ(on.neighbors(q, f, rows.data(), nullptr, 120), 120);
    pooled.insert(pooled.end(), rows.begin(), rows.end());
    if (f == 1) own_b = rows;
  }
  const auto spread = [&](const std::vector<std::size_t>& rows, int f) {
    double m0 = 0, m1 = 0, ss = 0;
    std::vector<std::array<double, 2>> goals;
    for (std::size_t r : rows) {
      const std::size_t d = r / GoalScene::kSteps, last = (d + 1) * GoalScene::kSteps - 1;
      double x[4];
      EXPECT_TRUE(on.sample(last, x, nullptr));
      goals.push_back({x[2 * f] / unit, x[2 * f + 1] / unit});
      m0 += goals.back()[0] / double(rows.size());
      m1 += goals.back()[1] / double(rows.size());
    }
    for (const auto& e : goals) ss += (e[0] - m0) * (e[0] - m0) + (e[1] - m1) * (e[1] - m1);
    return std::sqrt(ss / double(rows.size()));
  };
  std::array<double, 2> s{};
  for (int f = 0; f < 2; ++f) {
    s[f] = spread(pooled, f);
    EXPECT_NEAR(a.framings[f].goal_spread, s[f], 1e-9 * (1 + s[f])) << "framing " << f;
  }
  // Judged on its own local set alone, B would look more consistent than on the pooled
  // demonstrations: the scene tells the two estimates apart.
  EXPECT_LT(spread(own_b, 1), 0.9 * s[1]);
  EXPECT_LT(s[0], 1e-9) << "the demonstrations end together in A";
  EXPECT_GT(s[1], 0.1) << "and apart in B";
  const double floor = g.options(true).framing_goal_floor;
  const double ratio_off = b.framings[0].weight / b.framings[1].weight;
  const double ratio_on = a.framings[0].weight / a.framings[1].weight;
  EXPECT_NEAR(ratio_on / ratio_off, std::pow((floor + s[1]) / (floor + s[0]), 2), 1e-6 * ratio_on / ratio_off);
  EXPECT_GT(a.framings[0].weight, 0.99);
}

// GoalScene taught to a model with the stable end and to one without it.
struct StableEndScene {
  const GoalScene g;
  Model on, off;
  static Options options(const GoalScene& g, bool stable_end) {
    Options o = g.options(false);
    o.stable_end = stable_end;
    return o;
  }
  StableEndScene() : on(options(g, true)), off(options(g, false)) {
    g.teach(on, true);
    g.teach(off, true);
  }
};

// The stable end (Options::stable_end) on GoalScene: every demonstration moves straight to its goal,
// so in both framings every local sample approaches its own goal. From a query beyond the goal the
// GMR keeps the demonstrations' direction (away from the goal); the stable end must turn it so that
// e . y = -rate |e|^2 exactly, e = x_q - mean goal, rate the local samples' least-squares rate.
TEST(ModelStableEnd, TurnsARecedingPredictionToTheDemonstratedRate) {
  StableEndScene scene;
  const GoalScene& g = scene.g;
  Model &on = scene.on, &off = scene.off;
  const double q[4] = {-0.8, 0.6, -0.7, 0.5};
  Prediction a, b;
  ASSERT_EQ(on.predict(q, a), Status::kOk);
  ASSERT_EQ(off.predict(q, b), Status::kOk);
  for (int f = 0; f < 2; ++f) {  // reference from the local rows and their demonstrations' last samples
    std::vector<std::size_t> rows(120);
    ASSERT_EQ(on.neighbors(q, f, rows.data(), nullptr, 120), 120);
    double net = 0, ee_sum = 0, goal[2] = {0, 0};
    for (std::size_t r : rows) {
      const std::size_t d = r / GoalScene::kSteps, k = r % GoalScene::kSteps, last = GoalScene::kSteps - 1;
      double ey = 0;
      for (int i = 0; i < 2; ++i) {
        const double gi = g.xs[d][last * 4 + 2 * f + i], e = g.xs[d][k * 4 + 2 * f + i] - gi;
        ey += e * g.ys[d][k * 2 + i];
        ee_sum += e * e;
        goal[i] += gi / 120.0;
      }
      ASSERT_LE(ey, 0.0) << "every sample approaches its goal (its last one is on it)";
      net -= ey;
    }
    const double rate = net / ee_sum;
    const double e[2] = {q[2 * f] - goal[0], q[2 * f + 1] - goal[1]};
    const double* y0 = b.framings[f].prediction.data();
    ASSERT_GT(e[0] * y0[0] + e[1] * y0[1], 0.0) << "without it the prediction recedes from the goal";
    const double* y1 = a.framings[f].prediction.data();
    EXPECT_NEAR(a.framings[f].stable_end_rate, rate, 1e-9 * rate);
    EXPECT_NEAR(e[0] * y1[0] + e[1] * y1[1], -rate * (e[0] * e[0] + e[1] * e[1]), 1e-9);
    EXPECT_NEAR((y1[0] - y0[0]) * e[1] - (y1[1] - y0[1]) * e[0], 0.0, 1e-9) << "moved along e only";
    EXPECT_EQ(b.framings[f].stable_end_rate, 0.0);
  }
}

// The same scene, queried behind the starts and beside the lines, where the GMR already approaches
// the goal but more slowly than the local samples' rate asks: the stable end keeps its direction and
// brings its speed to the demonstrated approach speed from there, min(rate |e|, max_i |y_i|), never
// slowing it. Both bounds must be met among the queries: rate |e| where it is within the local
// speeds (near the goal: a slow prediction is not blown up to the local top speed), the fastest
// local sample where not.
TEST(ModelStableEnd, BringsASlowApproachAlongItselfToTheDemonstratedApproachSpeed) {
  StableEndScene scene;
  const GoalScene& g = scene.g;
  Model &on = scene.on, &off = scene.off;
  int by_rate = 0, by_speed = 0;
  for (const auto& q : std::vector<std::array<double, 4>>{
           {0.75, -0.25, 0.85, -0.05}, {1.25, 0.5, 1.35, 0.7}, {0.75, -0.5, 0.85, -0.3}, {2.4, 0.9, 2.5, 1.0}}) {
    Prediction a, b;
    ASSERT_EQ(on.predict(q.data(), a), Status::kOk);
    ASSERT_EQ(off.predict(q.data(), b), Status::kOk);
    for (int f = 0; f < 2; ++f) {
      std::vector<std::size_t> rows(120);
      ASSERT_EQ(on.neighbors(q.data(), f, rows.data(), nullptr, 120), 120);
      double net = 0, ee_sum = 0, vmax = 0, goal[2] = {0, 0};
      for (std::size_t r : rows) {
        const std::size_t d = r / GoalScene::kSteps, k = r % GoalScene::kSteps, last = GoalScene::kSteps - 1;
        for (int i = 0; i < 2; ++i) {
          const double gi = g.xs[d][last * 4 + 2 * f + i], e = g.xs[d][k * 4 + 2 * f + i] - gi;
          net -= e * g.ys[d][k * 2 + i];
          ee_sum += e * e;
          goal[i] += gi / 120.0;
        }
        vmax = std::max(vmax, std::hypot(g.ys[d][k * 2], g.ys[d][k * 2 + 1]));
      }
      const double rate = net / ee_sum;
      const double e[2] = {q[2 * f] - goal[0], q[2 * f + 1] - goal[1]};
      const double* y0 = b.framings[f].prediction.data();
      const double ey = e[0] * y0[0] + e[1] * y0[1], ee = e[0] * e[0] + e[1] * e[1];
      if (!(ey < 0.0 && ey + rate * ee > 0.0)) continue;  // receding, or fast enough: other tests
      const double at_rate = rate * std::sqrt(ee);
      const double k = std::max(1.0, std::min(at_rate, vmax) / std::hypot(y0[0], y0[1]));
      (at_rate < vmax ? by_rate : by_speed) += 1;
      const double* y1 = a.framings[f].prediction.data();
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(y1[i], k * y0[i], 1e-9 * (1 + std::abs(y0[i])));
      EXPECT_NEAR(a.framings[f].stable_end_rate, rate, 1e-9 * rate);
    }
  }
  EXPECT_GT(by_rate, 0) << "no query where the rate is within the local speeds";
  EXPECT_GT(by_speed, 0) << "no query where the fastest local sample bounds it";
}

// Circling demonstrations in two framings (hand - origin, and the same shifted by 0.2 d in x): d = 0..3
// counter-clockwise at radii 1.0-1.15, d = 4..7 clockwise at radii 1.5-1.65; 150 samples over 1.25
// turns each, demonstration ids 10 + d, taught to both models.
Options circles_options(int num_neighbors) {
  Options o;
  o.state_dim = 4;
  o.output_dim = 2;
  o.framings = {{0, 1}, {2, 3}};
  o.num_neighbors = num_neighbors;
  return o;
}

void teach_circles(Model& a, Model& b, int demos) {
  for (int d = 0; d < demos; ++d)
    for (int k = 0; k < 150; ++k) {
      const double t = 2.5 * M_PI * k / 149.0, r = (d < 4 ? 1.0 : 1.5) + 0.05 * (d % 4), s = d < 4 ? 1.0 : -1.0;
      const double x[4] = {r * std::cos(t), s * r * std::sin(t), r * std::cos(t) + 0.2 * d, s * r * std::sin(t)};
      const double y[2] = {-r * std::sin(t), s * r * std::cos(t)};
      ASSERT_EQ(a.insert(x, y, 10 + d), Status::kOk);
      ASSERT_EQ(b.insert(x, y, 10 + d), Status::kOk);
    }
}

// Demonstrations that circle (half of the motion recedes from the goal) get no stable end: the
// predictions are those without it, bit for bit.
TEST(ModelStableEnd, LeavesMotionThatDoesNotApproachItsGoalAlone) {
  Options o = circles_options(200);
  Options o_on = o;
  o_on.stable_end = true;
  Model on(o_on), off(o);
  teach_circles(on, off, 4);
  for (double a : {0.3, 1.7, 3.9, 5.2}) {
    const double q[4] = {std::cos(a), std::sin(a), std::cos(a) + 0.1, std::sin(a)};
    Prediction p1, p0;
    ASSERT_EQ(on.predict(q, p1), Status::kOk);
    ASSERT_EQ(off.predict(q, p0), Status::kOk);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(p1.mean[i], p0.mean[i]);
    for (int f = 0; f < 2; ++f) EXPECT_EQ(p1.framings[f].stable_end_rate, 0.0);
  }
}

// Options::path_attraction on circling demonstrations, queried off their path: counter-clockwise
// circles of radii 1.0-1.15 and clockwise ones of radii 1.5-1.65 (a pass the other way), queries
// at radius 1.3 and one at 3.0. Each framing's prediction y loses (|y| / max(s, |c|)) times c, the
// part across y of e = x_q - p, p the mean of the 8 local samples nearest x_q in the framing's own
// dimensions among those moving with y (y_i . y > 0), s the local set's RMS spread there (the
// reference is computed here from the stored rows): its speed along y stays, the correction points
// toward p, and past one spread of offset (the far query) it stays |y|.
TEST(ModelPathAttraction, PullsAcrossThePredictionTowardTheNearestPathAlongIt) {
  Options o = circles_options(300);
  Options o_on = o;
  o_on.path_attraction = true;
  Model on(o_on), off(o);
  teach_circles(on, off, 8);
  int filtered = 0;  // framings where the 8 nearest local samples include one moving against y
  int capped = 0;    // framings whose offset across y exceeds the local spread
  for (double a : {0.3, 1.7, 3.9, 5.0}) {
    const double rq = a < 5.0 ? 1.3 : 3.0;  // the last query far outside every circle
    const double q[4] = {rq * std::cos(a), rq * std::sin(a), rq * std::cos(a) + 0.1, rq * std::sin(a)};
    Prediction p1, p0;
    ASSERT_EQ(on.predict(q, p1), Status::kOk);
    ASSERT_EQ(off.predict(q, p0), Status::kOk);
    for (int f = 0; f < 2; ++f) {
      const double* y0 = p0.framings[f].prediction.data();
      std::vector<std::size_t> rows(300);
      ASSERT_EQ(on.neighbors(q, f, rows.data(), nullptr, 300), 300);
      std::vector<std::pair<double, std::size_t>> near, any;
      double mean[2] = {0, 0}, sq[2] = {0, 0};
      for (std::size_t r : rows) {
        double x[4], y[2];
        ASSERT_TRUE(on.sample(r, x, y));
        const double u = x[2 * f], v = x[2 * f + 1];
        const double d = (u - q[2 * f]) * (u - q[2 * f]) + (v - q[2 * f + 1]) * (v - q[2 * f + 1]);
        if (y[0] * y0[0] + y[1] * y0[1] > 0) near.emplace_back(d, r);
        any.emplace_back(d, y[0] * y0[0] + y[1] * y0[1] > 0 ? 0 : 1);
        mean[0] += u / 300;
        mean[1] += v / 300;
        sq[0] += u * u / 300;
        sq[1] += v * v / 300;
      }
      std::sort(near.begin(), near.end());
      std::sort(any.begin(), any.end());
      for (int i = 0; i < 8; ++i) filtered += any[static_cast<std::size_t>(i)].second == 1 ? 1 : 0;
      ASSERT_GE(near.size(), 8u);
      double pnt[2] = {0, 0};
      for (int i = 0; i < 8; ++i) {
        double x[4];
        ASSERT_TRUE(on.sample(near[static_cast<std::size_t>(i)].second, x, nullptr));
        pnt[0] += x[2 * f] / 8;
        pnt[1] += x[2 * f + 1] / 8;
      }
      const double spread = std::sqrt(sq[0] - mean[0] * mean[0] + sq[1] - mean[1] * mean[1]);
      const double* y1 = p1.framings[f].prediction.data();
      const double yy = y0[0] * y0[0] + y0[1] * y0[1];
      const double e[2] = {q[2 * f] - pnt[0], q[2 * f + 1] - pnt[1]};
      const double ey = e[0] * y0[0] + e[1] * y0[1];
      const double across = std::hypot(e[0] - ey / yy * y0[0], e[1] - ey / yy * y0[1]);
      const double rate = std::sqrt(yy) / std::max(spread, across);  // the pull stays |y| past s
      capped += across > spread ? 1 : 0;
      EXPECT_NEAR(p1.framings[f].path_attraction_rate, rate, 1e-9 * rate);
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(y1[i], y0[i] - rate * (e[i] - ey / yy * y0[i]), 1e-9);
      EXPECT_NEAR((y1[0] - y0[0]) * y0[0] + (y1[1] - y0[1]) * y0[1], 0.0, 1e-9) << "the speed along y stays";
      EXPECT_LT((y1[0] - y0[0]) * e[0] + (y1[1] - y0[1]) * e[1], 0.0) << "toward p";
      EXPECT_EQ(p0.framings[f].path_attraction_rate, 0.0);
    }
  }
  EXPECT_GT(filtered, 0) << "the scene must put a pass the other way among the nearest samples";
  EXPECT_GT(capped, 0) << "the far query must be farther off the path than the local spread";
  EXPECT_LT(capped, 8) << "the near queries must lie within it";
}

// Two models, an option under test on and off, taught the same samples (one demonstration).
struct OnOff {
  //! Options of one framing over every state dimension, N local points.
  static Options lone_framing(int state_dim, int output_dim, int n) {
    Options o;
    o.state_dim = state_dim;
    o.output_dim = output_dim;
    o.num_neighbors = n;
    return o;
  }
  //! Lone framing, N = 100, M = 1, with `flag` on and off, taught teach_line().
  static Options line_options(bool Options::*flag, bool value) {
    Options o = lone_framing(2, 2, 100);
    o.num_components = 1;
    o.*flag = value;
    return o;
  }
  Model on, off;
  OnOff(const Options& with, const Options& without) : on(with), off(without) {}
  explicit OnOff(bool Options::*flag) : OnOff(line_options(flag, true), line_options(flag, false)) { teach_line(); }
  void insert(const double* x, const double* y) {
    ASSERT_EQ(on.insert(x, y, 1), Status::kOk);
    ASSERT_EQ(off.insert(x, y, 1), Status::kOk);
  }
  void predict(const double* q, Prediction& p_on, Prediction& p_off) {
    ASSERT_EQ(on.predict(q, p_on), Status::kOk);
    ASSERT_EQ(off.predict(q, p_off), Status::kOk);
  }
  //! The field y = (1 + 2 x0, 0) along a line, x0 in [0, 1], 300 samples; x1 a little noise.
  void teach_line() {
    for (int k = 0; k < 300; ++k) {
      const double x0 = k / 299.0, x[2] = {x0, 0.01 * std::sin(7.0 * k)}, y[2] = {1.0 + 2.0 * x0, 0.0};
      insert(x, y);
    }
  }
  //! The 100 local rows of a query (lone framing, N = 100) into rows.
  void local_rows(const double* q, std::vector<std::size_t>& rows) {
    rows.resize(100);
    ASSERT_EQ(on.neighbors(q, 0, rows.data(), nullptr, 100), 100);
  }
};

// A framing whose GMR conditions on more dimensions than the outputs (a lone framing of all four)
// has no path to be pulled to: the predictions equal those without the option, bit for bit.
TEST(ModelPathAttraction, LeavesAFramingOfOtherDimensionsAlone) {
  const Options o = OnOff::lone_framing(4, 2, 100);
  Options o_on = o;
  o_on.path_attraction = true;
  OnOff m(o_on, o);
  for (int k = 0; k < 300; ++k) {
    const double a = 0.02 * k;
    const double x[4] = {std::cos(a), std::sin(a), 0.5 * a, 1.0}, y[2] = {-std::sin(a), std::cos(a)};
    m.insert(x, y);
  }
  const double q[4] = {1.3, 0.4, 1.0, 1.1};
  Prediction p1, p0;
  m.predict(q, p1, p0);
  EXPECT_EQ(p1.mean[0], p0.mean[0]);
  EXPECT_EQ(p1.mean[1], p0.mean[1]);
  EXPECT_EQ(p1.framings[0].path_attraction_rate, 0.0);
}

// Options::local_speed_cap on a field that speeds up along a line, y = (1 + 2 x0, 0) for x0 in
// [0, 1]: a linear regression asked at x0 = 5 extrapolates to 11, the cap holds it at the fastest
// local sample; at x0 = 0.5 the prediction is slower than that and left alone, bit for bit.
TEST(ModelLocalSpeedCap, HoldsAnExtrapolationToTheFastestLocalSample) {
  OnOff m(&Options::local_speed_cap);
  const double far[2] = {5.0, 0.0}, near[2] = {0.5, 0.0};
  Prediction p1, p0;
  m.predict(far, p1, p0);
  std::vector<std::size_t> rows;
  m.local_rows(far, rows);
  double top = 0.0;
  for (std::size_t r : rows) {
    double x[2], y[2];
    ASSERT_TRUE(m.on.sample(r, x, y));
    top = std::max(top, std::hypot(y[0], y[1]));
  }
  EXPECT_GT(std::hypot(p0.mean[0], p0.mean[1]), 2.0 * top) << "without the cap the regression extrapolates";
  EXPECT_NEAR(std::hypot(p1.mean[0], p1.mean[1]), top, 1e-9 * top);
  EXPECT_NEAR(p1.mean[1] / p1.mean[0], p0.mean[1] / p0.mean[0], 1e-9) << "the direction is kept";
  m.predict(near, p1, p0);
  EXPECT_EQ(p1.mean[0], p0.mean[0]);
  EXPECT_EQ(p1.mean[1], p0.mean[1]);
}

// Options::state_unit: 400 random points in the unit square, then 300 far off in x only (x in
// [10, 30]), which stretch x's standard deviation and not y's. With a fixed unit the N = 30 nearest
// of a query in the square are its Euclidean nearest in raw units (brute force), before and after
// the far points; with a scale per dimension the far points squash x and the set changes.
TEST(ModelUnits, TheLocalSetIsTheRawEuclideanOneWhateverTheOtherDataSpread) {
  Options with = OnOff::lone_framing(2, 2, 30), without = with;
  with.state_unit = 0.5;
  with.output_unit = 2.0;
  OnOff m(with, without);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::array<double, 2>> pts;
  for (int k = 0; k < 400; ++k) {
    pts.push_back({u(rng), u(rng)});
    const double y[2] = {1.0, 0.0};
    m.insert(pts.back().data(), y);
  }
  const double q[2] = {0.45, 0.55};
  const auto local = [&](Model& model) {
    std::vector<std::size_t> rows(30);
    EXPECT_EQ(model.neighbors(q, 0, rows.data(), nullptr, 30), 30);
    std::sort(rows.begin(), rows.end());
    return rows;
  };
  std::vector<std::size_t> euclid(pts.size());
  std::iota(euclid.begin(), euclid.end(), std::size_t{0});
  const auto d2 = [&](std::size_t i) { return std::pow(pts[i][0] - q[0], 2) + std::pow(pts[i][1] - q[1], 2); };
  std::sort(euclid.begin(), euclid.end(), [&](std::size_t a, std::size_t b) { return d2(a) < d2(b); });
  euclid.resize(30);
  std::sort(euclid.begin(), euclid.end());
  const auto on_before = local(m.on), off_before = local(m.off);
  EXPECT_EQ(on_before, euclid);
  for (int k = 0; k < 300; ++k) {
    const double x[2] = {10.0 + 20.0 * u(rng), u(rng)}, y[2] = {1.0, 0.0};
    m.insert(x, y);
  }
  EXPECT_EQ(local(m.on), euclid) << "the far points move no neighbour in a fixed unit";
  EXPECT_NE(local(m.off), off_before) << "per-dimension scales: the far points reshape the local set";
}

// Options::bounded_extrapolation with M = 1 on y = 1 + 2 x0 (exactly linear): far from its local
// set the regression is taken at the edge of the local Gaussian's 95 % ellipse, x_mu + (r / |u|)
// (x_q - x_mu), |u| the query's Mahalanobis distance in the local set's own mean and covariance.
TEST(ModelBoundedExtrapolation, TakesAFarQueryToTheEdgeOfItsLocalData) {
  OnOff m(&Options::bounded_extrapolation);
  const double far[2] = {5.0, 0.0}, near[2] = {0.5, 0.0};
  std::vector<std::size_t> rows;  // the far query's local set: its mean and covariance
  m.local_rows(far, rows);
  Eigen::MatrixXd X(2, 100);
  for (int j = 0; j < 100; ++j) {
    double x[2], y[2];
    ASSERT_TRUE(m.on.sample(rows[static_cast<std::size_t>(j)], x, y));
    X.col(j) << x[0], x[1];
  }
  const Eigen::Vector2d mu = X.rowwise().mean();
  const Eigen::MatrixXd C = (X.colwise() - mu) * (X.colwise() - mu).transpose() / 100.0;
  const Eigen::Vector2d off = Eigen::Vector2d(far[0], far[1]) - mu;
  const double maha = std::sqrt(off.dot(C.inverse() * off)), r = ilogmr::chi_radius_95(2);
  const double edge = 1.0 + 2.0 * (mu[0] + r / maha * off[0]);
  Prediction p1, p0;
  m.predict(far, p1, p0);
  EXPECT_NEAR(p0.mean[0], 11.0, 0.05) << "the plain regression extrapolates the line";
  EXPECT_NEAR(p1.mean[0], edge, 0.01 * edge) << "bounded: the line at the local ellipse's edge";
  EXPECT_LT(p1.mean[0], 1.0 + 2.0 * (X.row(0).maxCoeff() + 0.5));
  m.predict(near, p1, p0);  // inside the local data: the paper's GMR, bit for bit
  EXPECT_EQ(p1.mean[0], p0.mean[0]);
  EXPECT_EQ(p1.mean[1], p0.mean[1]);
}

TEST(ModelGoal, FloorMustBePositive) {
  Options o = GoalScene().options(true);
  o.framing_goal_floor = 0.0;
  EXPECT_THROW(Model{o}, std::invalid_argument);
}

// Options::context_radius on a 5-D state: framings {0, 1, 4} and {2, 3, 4} share dimension 4, the
// context, which takes one of four values per sample (0, 0.3, 0.6 with 400 samples each and 0.9
// with 30), plus a little noise: close enough that ungated local sets mix them. N = 60.
struct GateScene {
  static constexpr int kPerCluster = 400;
  static constexpr int kN = 150;  // the local sets of the ungated model reach the next cluster
  Options options(double radius) const {
    Options o;
    o.state_dim = 5;
    o.output_dim = 2;
    o.framings = {{0, 1, 4}, {2, 3, 4}};
    o.num_neighbors = kN;
    o.num_components = 1;
    o.warm_start = false;
    o.framing_error_memory = 0;
    o.brute_force_tail = 200;
    o.context_radius = radius;
    return o;
  }
  // tight: the other contexts' samples crowd x0, x1 near 0 (spread 0.1), so that ungated local
  // sets near x = 0 mix contexts.
  void teach(Model& m, bool tight = false) const {
    std::mt19937_64 rng(41);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int c = 0; c < 4; ++c)
      for (int i = 0; i < (c < 3 ? kPerCluster : 30); ++i) {
        const double s = tight && c != 1 ? 0.1 : 1.0;
        const double x[5] = {s * g(rng), s * g(rng), g(rng), g(rng), 0.3 * c + 0.01 * g(rng)};
        const double y[2] = {x[0] + c * x[2], x[1] - c};
        ASSERT_EQ(m.insert(x, y, c), Status::kOk);
      }
  }
};

// The reference: the n nearest rows by (standardized distance in the framing's dims, row), among
// those whose context lies within the radius, the context (dimension 4) then out of the distance;
// all rows, in all the framing's dims, when radius <= 0.
std::vector<std::size_t> brute_local_set(const Model& m, const double* q, const std::vector<int>& dims, double radius,
                                         int n) {
  std::array<double, 7> mean{}, sd{};
  m.statistics(mean.data(), sd.data());
  std::vector<std::pair<double, std::size_t>> all;
  for (std::size_t i = 0; i < m.size(); ++i) {
    double x[5];
    m.sample(i, x, nullptr);
    if (radius > 0.0 && std::abs(x[4] - q[4]) > radius) continue;
    double d = 0.0;
    for (int k : dims)
      if (radius <= 0.0 || k != 4)
        d += (x[k] - q[k]) * (x[k] - q[k]) / (sd[static_cast<std::size_t>(k)] * sd[static_cast<std::size_t>(k)]);
    all.emplace_back(d, i);
  }
  std::sort(all.begin(), all.end());
  std::vector<std::size_t> rows;
  for (int j = 0; j < n && j < static_cast<int>(all.size()); ++j)
    rows.push_back(all[static_cast<std::size_t>(j)].second);
  return rows;
}

TEST(ModelGate, LocalSetsAreTheNearestAdmittedRowsOrAllWhenTooFew) {
  const GateScene g;
  Model m(g.options(0.1));
  g.teach(m);
  // context 0.31: the 400 of 0.3 admitted (>= N); 0.905: the 30 of 0.9 (< N), so ungated
  for (double context : {0.31, 0.905, 9.0}) {
    const double q[5] = {0.3, -0.2, 0.1, 0.4, context};
    const bool gated = context < 0.5;
    for (int f = 0; f < 2; ++f) {
      std::vector<std::size_t> rows(GateScene::kN);
      ASSERT_EQ(m.neighbors(q, f, rows.data(), nullptr, GateScene::kN), GateScene::kN);
      const auto want =
          brute_local_set(m, q, m.framings()[static_cast<std::size_t>(f)], gated ? 0.1 : 0.0, GateScene::kN);
      EXPECT_EQ(rows, want) << "context " << context << ", framing " << f;
      double x[5];
      for (std::size_t r : rows) {
        ASSERT_TRUE(m.sample(r, x, nullptr));
        if (gated) {
          EXPECT_LE(std::abs(x[4] - context), 0.1);
        }
      }
    }
  }
}

// The gate matches the context, so the gated search leaves it out of its metric: a query whose
// context moves within the cluster (every admitted row still admitted) keeps its local sets and,
// conditioning on the framings' own dimensions, its prediction bit for bit. Ungated, the context
// is a coordinate of the search and the local sets move with it.
TEST(ModelGate, TheContextWithinTheGateMovesNoLocalSet) {
  const GateScene g;
  Model gated(g.options(0.1)), off(g.options(0.0));
  g.teach(gated);
  g.teach(off);
  const double qa[5] = {0.3, -0.2, 0.1, 0.4, 0.30}, qb[5] = {0.3, -0.2, 0.1, 0.4, 0.33};
  const auto local = [](Model& m, const double* q, int f) {
    std::vector<std::size_t> rows(GateScene::kN);
    EXPECT_EQ(m.neighbors(q, f, rows.data(), nullptr, GateScene::kN), GateScene::kN);
    return rows;
  };
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(local(gated, qa, f), local(gated, qb, f)) << "framing " << f;
    EXPECT_NE(local(off, qa, f), local(off, qb, f)) << "framing " << f;
  }
  Prediction pa, pb;
  ASSERT_EQ(gated.predict(qa, pa), Status::kOk);
  ASSERT_EQ(gated.predict(qb, pb), Status::kOk);
  EXPECT_EQ(std::memcmp(pa.mean.data(), pb.mean.data(), sizeof(pa.mean)), 0);
}

// With fixed units and the gate, a task's model does not depend on another task's data stored
// outside its context: the context-0.3 cluster's predictions with the contexts 0 and 0.6 stored
// beside it equal (to rounding: the data's means still centre the coordinates) those with it
// alone, over a run of warm-started predictions. With the data's per-dimension scales the other
// contexts reshape its search and its fits.
TEST(ModelGate, WithUnitsATaskIgnoresTheOtherContextsData) {
  const GateScene g;
  Options units = g.options(0.1);
  units.state_unit = 1.0;
  units.output_unit = 1.0;
  units.warm_start = true;
  units.framing_error_memory = 20;
  Options own = units;
  own.state_unit = own.output_unit = 0.0;
  Model alone(units), all(units), alone_own(own), all_own(own);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < GateScene::kPerCluster; ++i) {
      const double x[5] = {n01(rng), n01(rng), n01(rng), n01(rng), 0.3 * c + 0.01 * n01(rng)};
      const double y[2] = {x[0] + c * x[2], x[1] - c};
      for (Model* m : {&all, &all_own}) {
        ASSERT_EQ(m->insert(x, y, c), Status::kOk);
      }
      if (c != 1) continue;
      for (Model* m : {&alone, &alone_own}) {
        ASSERT_EQ(m->insert(x, y, c), Status::kOk);
      }
    }
  double worst = 0.0, worst_own = 0.0;
  for (int k = 0; k < 20; ++k) {
    const double q[5] = {0.3 - 0.03 * k, -0.2 + 0.02 * k, 0.1, 0.4 - 0.01 * k, 0.3};
    Prediction a, b, ao, bo;
    ASSERT_EQ(alone.predict(q, a), Status::kOk);
    ASSERT_EQ(all.predict(q, b), Status::kOk);
    ASSERT_EQ(alone_own.predict(q, ao), Status::kOk);
    ASSERT_EQ(all_own.predict(q, bo), Status::kOk);
    for (std::size_t i = 0; i < 2; ++i) {
      worst = std::max(worst, std::abs(a.mean[i] - b.mean[i]));
      worst_own = std::max(worst_own, std::abs(ao.mean[i] - bo.mean[i]));
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(worst_own, 1e-6) << "the data's scales: the other contexts move the prediction";
}

TEST(ModelGate, PredictionsDoNotDependOnThePreviousQuery) {
  const GateScene g;
  Model a(g.options(0.1)), b(g.options(0.1)), off(g.options(0.0));
  g.teach(a, true);
  g.teach(b, true);
  g.teach(off, true);
  const double q1[5] = {0.3, -0.2, 0.1, 0.4, 0.6}, q2[5] = {0.1, 0.0, -0.3, 0.2, 0.3};
  Prediction p1, pa, pb, po;
  ASSERT_EQ(a.predict(q1, p1), Status::kOk);  // a's previous local sets are outside q2's gate
  ASSERT_EQ(a.predict(q2, pa), Status::kOk);
  ASSERT_EQ(b.predict(q2, pb), Status::kOk);
  ASSERT_EQ(off.predict(q2, po), Status::kOk);
  EXPECT_EQ(std::memcmp(pa.mean.data(), pb.mean.data(), sizeof(pa.mean)), 0);
  // cluster 1's y = (x0 + x2, x1 - 1): the gated local fit recovers it; ungated sets mix clusters
  EXPECT_NEAR(pa.mean[1], q2[1] - 1.0, 0.05);
  EXPECT_GT(std::abs(po.mean[0] - pa.mean[0]) + std::abs(po.mean[1] - pa.mean[1]), 1e-6);
}

TEST(ModelGate, OffWithoutASharedDimensionAndRadiusValidated) {
  const GateScene g;
  Options lone = g.options(0.1), lone_off = g.options(0.0);
  lone.framings = lone_off.framings = {{0, 1, 2, 3, 4}};
  Model a(lone), b(lone_off);
  g.teach(a);
  g.teach(b);
  const double q[5] = {0.3, -0.2, 0.1, 0.4, 0.31};
  Prediction pa, pb;
  ASSERT_EQ(a.predict(q, pa), Status::kOk);
  ASSERT_EQ(b.predict(q, pb), Status::kOk);
  EXPECT_EQ(std::memcmp(pa.mean.data(), pb.mean.data(), sizeof(pa.mean)), 0) << "one framing: no context";
  for (double bad : {-0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    Options o = g.options(bad);
    EXPECT_THROW(Model{o}, std::invalid_argument) << bad;
  }
}

}  // namespace
