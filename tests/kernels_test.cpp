// The SoA kernels of src/ilogmr/kernels.cpp against plain Eigen expressions.
#include "ilogmr/kernels.hpp"

#include "ilogmr/neighbor_index.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

namespace kernels = ilogmr::kernels;

TEST(Kernels, ExpShiftedMatchesExpWithinTwoUlp) {
  // The kernel is Eigen 3.4's packet exp (what EM used for most points before; Eigen computed the
  // unaligned head and the tail of an array with std::exp), so it agrees with both to ~1 ulp.
  for (const int n : {1, 3, 4, 7, 8, 501}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(n));
    std::uniform_real_distribution<double> u(-800.0, 0.0), s(-1.0, 1.0);
    Eigen::ArrayXd a(n), m(n), sum(n);
    for (int j = 0; j < n; ++j) {
      const double x = j % 5 == 0 ? u(rng) : 40.0 * s(rng);  // wide and near zero
      m[j] = 3.0 * s(rng);
      a[j] = m[j] + std::min(x, 0.0);
      sum[j] = s(rng);
    }
    const Eigen::ArrayXd want = (a - m).max(-700.0).unaryExpr([](double x) { return std::exp(x); });
    const Eigen::ArrayXd want_sum = sum + want;
    Eigen::ArrayXd out(n), got_sum = sum;
    kernels::exp_shifted(a.data(), m.data(), n, out.data(), got_sum.data());
    for (int j = 0; j < n; ++j) {
      EXPECT_LE(std::abs(out[j] - want[j]), 4.5e-16 * want[j]) << "n " << n << " j " << j << " x " << a[j] - m[j];
      EXPECT_NEAR(got_sum[j], want_sum[j], 1e-15 * (1.0 + std::abs(want_sum[j])));
    }
  }
}

TEST(Kernels, Atan2NonnegMatchesStdAtan2WithinTwoUlp) {
  // Every branch of the reduction (t = y / x below 0.66, up to tan(3 pi / 8), above it, and the
  // axes), both ends of each, and random ratios over 30 decades.
  std::vector<double> y, x;
  for (const double t :
       {0.0, 1e-300, 1e-8, 0.3, 0.66, 0.6600000000000001, 1.0, 2.414213562373095, 2.4142135623730954, 10.0, 1e8}) {
    y.push_back(t);
    x.push_back(1.0);
  }
  y.push_back(1.0);
  x.push_back(0.0);  // pi / 2
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> e(-15.0, 15.0), s(0.0, 2.0);
  for (int j = 0; j < 20001; ++j) {
    y.push_back(s(rng) * std::pow(10.0, e(rng)));
    x.push_back(s(rng));
  }
  const auto n = static_cast<Eigen::Index>(y.size());
  std::vector<double> out(y.size());
  kernels::atan2_nonneg(y.data(), x.data(), n, out.data());
  double worst = 0.0;
  for (std::size_t j = 0; j < y.size(); ++j) {
    const double want = std::atan2(y[j], x[j]);
    const double ulp = std::nextafter(want, 4.0) - want;
    worst = std::max(worst, std::abs(out[j] - want) / ulp);
    ASSERT_LE(std::abs(out[j] - want), 2.0 * ulp) << "y " << y[j] << " x " << x[j];
  }
  RecordProperty("worst_ulp", std::to_string(worst));
  // In place, and a tail shorter than a block gives the same values.
  std::vector<double> head(y.begin(), y.begin() + 7);
  kernels::atan2_nonneg(head.data(), x.data(), 7, head.data());
  for (int j = 0; j < 7; ++j) EXPECT_EQ(head[static_cast<std::size_t>(j)], out[static_cast<std::size_t>(j)]);
}

TEST(Kernels, WhitenRowsEqualsTheTriangularProduct) {
  const int d = 7;
  for (const int n : {1, 5, 8, 13, 64}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(n) + 17);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(d, d);
    for (int j = 0; j < d; ++j)
      for (int i = j; i < d; ++i) P(i, j) = g(rng) + (i == j ? 3.0 : 0.0);
    Eigen::VectorXd off(d);
    for (int i = 0; i < d; ++i) off[i] = g(rng);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> z(d, n), u(d, n);
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < n; ++j) z(i, j) = g(rng);
    std::vector<double> sq(static_cast<std::size_t>(n));
    for (const int rows : {d, 3}) {
      kernels::whiten_rows(z.data(), n, n, rows, P.data(), d, off.data(), sq.data(), u.data(), n);
      const Eigen::MatrixXd want = (P.topLeftCorner(rows, rows) * z.topRows(rows)).colwise() - off.head(rows);
      EXPECT_LT((u.topRows(rows) - want).cwiseAbs().maxCoeff(), 1e-12) << n << " " << rows;
      for (int j = 0; j < n; ++j) EXPECT_NEAR(sq[static_cast<std::size_t>(j)], want.col(j).squaredNorm(), 1e-10);
      if (n < 8) continue;
      // A point's arithmetic does not depend on where it falls: the first 5 points alone (the
      // remainder path) give the bits they had in the first block.
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> z5 = z.leftCols(5), u5(d, 5);
      std::vector<double> sq5(5);
      kernels::whiten_rows(z5.data(), 5, 5, rows, P.data(), d, off.data(), sq5.data(), u5.data(), 5);
      for (int j = 0; j < 5; ++j) EXPECT_EQ(sq5[static_cast<std::size_t>(j)], sq[static_cast<std::size_t>(j)]);
      EXPECT_TRUE((u5.topRows(rows).array() == u.topLeftCorner(rows, 5).array()).all());
    }
  }
}

// block_sq_distances: the neighbour search's metric (weighted_sq_distance_impl) bit for bit,
// and a block stopped early only when all four rows reach the bound.
TEST(Kernels, BlockSqDistancesEqualTheScalarMetric) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const int k : {1, 2, 3, 4, 5, 8, 21}) {
    const int nb = 5;
    std::vector<double> blocks(static_cast<std::size_t>(4 * k * nb)), q(static_cast<std::size_t>(k)),
        w(static_cast<std::size_t>(k)), out(static_cast<std::size_t>(4 * nb));
    for (double& v : blocks) v = g(rng);
    for (int d = 0; d < k; ++d) {
      q[static_cast<std::size_t>(d)] = g(rng);
      w[static_cast<std::size_t>(d)] = 0.5 + std::abs(g(rng));
    }
    std::vector<double> want(out.size());
    for (int r = 0; r < 4 * nb; ++r) {
      const double* b = blocks.data() + 4 * k * (r / 4) + r % 4;
      want[static_cast<std::size_t>(r)] =
          ilogmr::weighted_sq_distance_impl(q.data(), w.data(), k, [b](int d) { return b[4 * d]; });
    }
    const double inf = std::numeric_limits<double>::infinity();
    const double lo = kernels::block_sq_distances(blocks.data(), nb, k, q.data(), w.data(), inf, out.data());
    EXPECT_EQ(out, want) << "k " << k;
    EXPECT_EQ(lo, *std::min_element(want.begin(), want.end()));
    // With a bound: every value below it is exact, every other one at least the bound.
    const double bound = want[7];
    kernels::block_sq_distances(blocks.data(), nb, k, q.data(), w.data(), bound, out.data());
    for (std::size_t r = 0; r < out.size(); ++r) {
      if (want[r] < bound)
        EXPECT_EQ(out[r], want[r]);
      else
        EXPECT_GE(out[r], bound);
    }
  }
}

// Equal bit for bit with the baseline kernels; with fused multiply-adds (the x86-64-v3 clones),
// within the rounding of the products that fused away.
void expect_same(const Eigen::ArrayXXd& got, const Eigen::ArrayXXd& want, const char* what) {
  if (!kernels::fused()) {
    EXPECT_TRUE((got == want).all()) << what;
    return;
  }
  EXPECT_LE((got - want).abs().maxCoeff(), 1e-15 * (1.0 + want.abs().maxCoeff())) << what;
}

// fused() says which kernels run: log_density's base - 0.5 sq is one fused multiply-add or two
// roundings, and the two differ for these values.
TEST(Kernels, FusedSaysWhichKernelsRun) {
  const double base = 1.0 / 3.0, sq = 2.0 / 7.0 + 1e-9;
  double out = 0.0;
  kernels::log_density(base, &sq, 1, &out);
  const double separate = base - 0.5 * sq, one = std::fma(-0.5, sq, base);
  EXPECT_EQ(out, kernels::fused() ? one : separate);
  RecordProperty("fused", kernels::fused() ? "yes" : "no");
}

// The elementwise kernels of the E-step and the batch GMR: the Eigen expressions they replace,
// bit for bit with the baseline kernels (the same operations per element).
TEST(Kernels, ElementwiseKernelsEqualTheirEigenExpressions) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const int n : {1, 5, 8, 13, 500}) {
    const int dx = 3, dy = 2;
    Eigen::ArrayXd sq = Eigen::ArrayXd::NullaryExpr(n, [&] { return std::abs(g(rng)); }), out(n);
    kernels::log_density(-1.25, sq.data(), n, out.data());
    const Eigen::ArrayXd want_ld = -1.25 - 0.5 * sq;
    expect_same(out, want_ld, "log_density");
    using SoA = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const SoA u = SoA::NullaryExpr(dx, n, [&] { return g(rng); });
    const Eigen::MatrixXd a = Eigen::MatrixXd::NullaryExpr(dy + 1, dx, [&] { return g(rng); });  // rows 1..dy used
    const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(dy, [&] { return g(rng); });
    SoA p(dy, n), want_p(dy, n);
    kernels::affine_rows(u.data(), n, dx, n, a.data() + 1, a.outerStride(), b.data(), dy, p.data(), n);
    for (int i = 0; i < dy; ++i) {
      want_p.row(i) = a(1 + i, 0) * u.row(0);
      for (int t = 1; t < dx; ++t) want_p.row(i) += a(1 + i, t) * u.row(t);
      want_p.row(i).array() += b[i];
    }
    expect_same(p.array(), want_p.array(), "affine_rows");
    Eigen::ArrayXd h = Eigen::ArrayXd::NullaryExpr(n, [&] { return std::abs(g(rng)); }), h2 = h;
    const Eigen::ArrayXd s = Eigen::ArrayXd::NullaryExpr(n, [&] { return 1.0 + std::abs(g(rng)); });
    SoA acc = SoA::NullaryExpr(dy, n, [&] { return g(rng); }), want_acc = acc;
    kernels::divide_accumulate(h.data(), s.data(), n, p.data(), n, dy, acc.data(), n);
    h2 /= s;
    want_acc.array() += p.array().rowwise() * h2.transpose();
    EXPECT_TRUE((h == h2).all());
    expect_same(acc.array(), want_acc.array(), "divide_accumulate");
    SoA z = SoA::NullaryExpr(dx, n, [&] { return 10.0 * g(rng); }), want_z(dx, n);
    const double zm[dx] = {1.5, -2.0, 0.25}, zs[dx] = {3.0, 0.7, 1e-3};
    for (int t = 0; t < dx; ++t) want_z.row(t) = (z.row(t).array() - zm[t]) / zs[t];
    kernels::standardize_rows(z.data(), n, dx, n, zm, zs);
    EXPECT_TRUE((z.array() == want_z.array()).all());
  }
}

TEST(Kernels, DotAndLowerGram) {
  for (const int d : {1, 4, 5, 10}) {
    const int n = 29;
    std::mt19937_64 rng(static_cast<std::uint64_t>(d) + 5);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c(d, n);
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < n; ++j) c(i, j) = g(rng);
    EXPECT_NEAR(kernels::dot(c.row(0).data(), c.row(d - 1).data(), n), c.row(0).dot(c.row(d - 1)), 1e-12);
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(d, d);
    kernels::lower_gram(c.data(), n, d, n, 0.5, out.data(), d);
    const Eigen::MatrixXd want = 0.5 * c * c.transpose();
    for (int j = 0; j < d; ++j)
      for (int i = 0; i < d; ++i) {
        if (i >= j) {
          EXPECT_NEAR(out(i, j), want(i, j), 1e-12) << d << ": " << i << "," << j;
          // the same sums as dot(): bit-identical
          EXPECT_EQ(out(i, j), 0.5 * kernels::dot(c.row(i).data(), c.row(j).data(), n));
        } else {
          EXPECT_EQ(out(i, j), 0.0);  // the upper triangle is not written
        }
      }
  }
}

}  // namespace
