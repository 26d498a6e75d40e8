// Tick compute-time statistics (src/controller/tick_stats.hpp).
#include "controller/tick_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using ilogmr::controller::nearest_rank_index;
using ilogmr::controller::TickHistogram;
using ilogmr::controller::TickWindow;

double reference_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[nearest_rank_index(q, v.size())];
}

TEST(TickStats, NearestRank) {
  EXPECT_EQ(nearest_rank_index(0.99, 100), 98u);  // the 99th of 100
  EXPECT_EQ(nearest_rank_index(0.99, 1000), 989u);
  EXPECT_EQ(nearest_rank_index(0.5, 101), 50u);
  EXPECT_EQ(nearest_rank_index(0.99, 1), 0u);
  EXPECT_EQ(nearest_rank_index(1.0, 7), 6u);
}

TEST(TickWindow, P99AndMaxOfAWindowThenReset) {
  TickWindow w(1000);
  std::vector<double> values;
  for (int i = 1; i <= 100; ++i) values.push_back(i);
  std::shuffle(values.begin(), values.end(), std::mt19937(3));
  for (double v : values) w.add(v);
  const auto s = w.take();
  EXPECT_EQ(s.count, 100);
  EXPECT_EQ(s.p99_us, 99.0);
  EXPECT_EQ(s.p50_us, 50.0);
  EXPECT_EQ(s.max_us, 100.0);
  EXPECT_EQ(s.last_us, values.back());
  w.add(7.0);
  const auto t = w.take();
  EXPECT_EQ(t.count, 1) << "a new window after take()";
  EXPECT_EQ(t.p99_us, 7.0);
  EXPECT_EQ(t.max_us, 7.0);
  const auto empty = w.take();
  EXPECT_EQ(empty.count, 0);
  EXPECT_EQ(empty.max_us, 0.0);
}

TEST(TickWindow, BeyondCapacityMaxStillExact) {
  TickWindow w(10);
  for (int i = 0; i < 50; ++i) w.add(1.0);
  w.add(500.0);  // not kept for the percentiles, but the max sees it
  const auto s = w.take();
  EXPECT_EQ(s.count, 51);
  EXPECT_EQ(s.max_us, 500.0);
  EXPECT_EQ(s.p99_us, 1.0);
}

TEST(TickHistogram, QuantilesMatchSortedReferenceToOneBin) {
  std::mt19937_64 rng(11);
  std::lognormal_distribution<double> d(5.0, 0.6);  // ~150 us median, long tail
  TickHistogram h(1.0, 50000.0);
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) {
    const double x = d(rng);
    v.push_back(x);
    h.add(x);
  }
  for (double q : {0.5, 0.9, 0.99, 0.999}) {
    const double ref = reference_quantile(v, q);
    EXPECT_GE(h.quantile(q), ref - 1e-9) << q;
    EXPECT_LE(h.quantile(q), ref + 1.0) << q;
  }
  const auto s = h.summary();
  EXPECT_EQ(s.count, 20000);
  EXPECT_EQ(s.max_us, *std::max_element(v.begin(), v.end()));
}

TEST(TickHistogram, OverflowUsesTheExactMaximum) {
  TickHistogram h(1.0, 100.0);
  for (int i = 0; i < 98; ++i) h.add(10.0);
  h.add(5000.0);
  h.add(7000.0);
  EXPECT_EQ(h.quantile(0.5), 10.0);
  EXPECT_EQ(h.quantile(1.0), 7000.0);
  EXPECT_EQ(h.summary().max_us, 7000.0);
}

}  // namespace
