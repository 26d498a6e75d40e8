#include "ilogmr/standardizer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

namespace {

using ilogmr::Standardizer;

TEST(Standardizer, EqualsTwoPass) {
  const int d = 5, n = 5000;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> data(static_cast<std::size_t>(d * n));
  const double offset[d] = {1e6, -3.0, 0.0, 42.0, 1e-3};
  const double scale[d] = {0.01, 5.0, 1.0, 1e3, 1e-4};
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < d; ++k) data[static_cast<std::size_t>(i * d + k)] = offset[k] + scale[k] * g(rng);
  Standardizer s(d);
  for (int i = 0; i < n; ++i) s.add(&data[static_cast<std::size_t>(i * d)]);
  ASSERT_EQ(s.count(), static_cast<std::size_t>(n));
  for (int k = 0; k < d; ++k) {
    // two-pass reference in extended precision
    long double m = 0.0L;
    for (int i = 0; i < n; ++i) m += data[static_cast<std::size_t>(i * d + k)];
    m /= n;
    long double v = 0.0L;
    for (int i = 0; i < n; ++i) {
      const long double t = data[static_cast<std::size_t>(i * d + k)] - m;
      v += t * t;
    }
    v /= n;
    const double md = static_cast<double>(m), vd = static_cast<double>(v), sd = std::sqrt(vd);
    // Any double algorithm loses about eps * |mean| / stddev of the variance's precision.
    const double rel = 1e-12 + 1e-14 * std::abs(md) / sd;
    EXPECT_NEAR(s.mean(k), md, 1e-14 * (std::abs(md) + sd)) << k;
    EXPECT_NEAR(s.variance(k), vd, rel * vd) << k;
    EXPECT_NEAR(s.scale(k), sd, rel * sd) << k;
  }
}

TEST(Standardizer, ConstantAndSingleSampleDimensionsScaleToOne) {
  Standardizer s(2);
  const double a[2] = {3.0, 1e9};
  s.add(a);
  EXPECT_EQ(s.variance(0), 0.0);
  EXPECT_EQ(s.scale(0), 1.0);
  for (int i = 0; i < 100; ++i) s.add(a);
  EXPECT_EQ(s.scale(0), 1.0);
  EXPECT_EQ(s.scale(1), 1.0);
  EXPECT_DOUBLE_EQ(s.mean(1), 1e9);
}

// Options::state_unit / output_unit: dims [0, split) scale by the first unit and [split, dim) by
// the second whatever the data, where that unit is > 0 (0: the data's rule); the means stay the data's.
TEST(Standardizer, UnitsReplaceTheDataScales) {
  const int d = 5;
  Standardizer own(d), both(d), first(d);
  both.set_units(3, 0.25, 4.0);
  first.set_units(3, 0.25, 0.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double offset[d] = {0.5, -1.0, 2.0, 0.1, 7.0}, sd[d] = {0.1, 0.4, 0.05, 2.0, 0.0};
  for (int i = 0; i < 3000; ++i) {
    double v[d];
    for (int k = 0; k < d; ++k) v[k] = offset[k] + sd[k] * g(rng);
    own.add(v);
    both.add(v);
    first.add(v);
  }
  for (int k = 0; k < d; ++k) {
    EXPECT_EQ(both.mean(k), own.mean(k)) << k;
    EXPECT_EQ(both.scale(k), k < 3 ? 0.25 : 4.0) << k;
    EXPECT_EQ(first.scale(k), k < 3 ? 0.25 : own.scale(k)) << k;
  }
  EXPECT_NE(own.scale(0), 0.25);
  both.reset(d);
  EXPECT_EQ(both.scale(4), 4.0) << "reset keeps the units";
}

TEST(PublishedStatistics, ReaderAlwaysSeesAConsistentSnapshot) {
  // The writer publishes statistics in which every mean equals the count; a torn read
  // would mix counts.
  const int d = 20;
  Standardizer s(d);
  ilogmr::PublishedStatistics pub(d);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::vector<double> v(d);
    for (int i = 0; i < 200000; ++i) {
      // mean after i+1 samples of value (2j+1) for j=0..i is i+1.
      for (int k = 0; k < d; ++k) v[static_cast<std::size_t>(k)] = 2.0 * i + 1.0;
      s.add(v.data());
      pub.publish(s);
    }
    done = true;
  });
  ilogmr::StatisticsSnapshot snap;
  long reads = 0;
  std::size_t last = 0;
  while (!done || reads < 10) {
    pub.read(snap);
    ++reads;
    ASSERT_GE(snap.count, last);
    last = snap.count;
    for (int k = 0; k < d; ++k)
      ASSERT_NEAR(snap.mean[static_cast<std::size_t>(k)], static_cast<double>(snap.count), 1e-6 * (1.0 + snap.count));
  }
  writer.join();
  pub.read(snap);
  EXPECT_EQ(snap.count, 200000u);
}

}  // namespace
