#include "ilogmr/neighbor_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <thread>
#include <utility>
#include <vector>

#include "ilogmr/sample_store.hpp"

namespace {

using ilogmr::NeighborIndex;
using ilogmr::SampleStore;

// Reference: all distances of the rows the gate (nullable) admits, sorted by (distance, index), first k.
std::vector<std::pair<double, std::uint32_t>> brute_force(const SampleStore& s, std::size_t n,
                                                          const std::vector<int>& dims, const double* q,
                                                          const double* w, int k,
                                                          const ilogmr::ContextGate* gate = nullptr) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::size_t i = 0; i < n; ++i)
    if (gate == nullptr || gate->admits(static_cast<std::uint32_t>(i)))
      all.emplace_back(ilogmr::weighted_sq_distance(q, s.row(i), dims.data(), w, static_cast<int>(dims.size())),
                       static_cast<std::uint32_t>(i));
  std::sort(all.begin(), all.end());
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(k)));
  return all;
}

void check_query(const NeighborIndex& index, const SampleStore& store, int f, std::size_t n, int k,
                 std::mt19937_64& rng, int slot) {
  const auto& dims = index.framing(f);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.1, 10.0);
  std::vector<double> q(dims.size()), w(dims.size());
  for (std::size_t j = 0; j < dims.size(); ++j) {
    q[j] = 3.0 * g(rng);
    w[j] = u(rng);
  }
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<double> dist(static_cast<std::size_t>(k));
  ilogmr::SearchScratch scratch;
  // A third of the queries are gated on the framing's first dimension (the tree prunes the nodes
  // outside the gate): the result must be the brute force's among the admitted rows.
  ilogmr::ContextGate gate;
  const bool gated = rng() % 3 == 0;
  gate.store = &store;
  gate.nd = 1;
  gate.dims[0] = dims[0];
  gate.q[0] = q[0];
  gate.r2 = 9.0 * 0.45 * 0.45;
  // Every other query seeds the bound with the largest distance of k distinct random rows,
  // as predict() does with the previous neighbours: the result must not change.
  double seed = std::numeric_limits<double>::max();
  if (n >= static_cast<std::size_t>(k) && rng() % 2 == 0) {
    std::vector<std::uint32_t> rows(n);
    std::iota(rows.begin(), rows.end(), 0u);
    std::shuffle(rows.begin(), rows.end(), rng);
    seed = 0.0;
    for (int j = 0; j < k; ++j)
      seed = std::max(seed, ilogmr::weighted_sq_distance(q.data(), store.row(rows[static_cast<std::size_t>(j)]),
                                                         dims.data(), w.data(), static_cast<int>(dims.size())));
  }
  if (gated) seed = std::numeric_limits<double>::max();  // the seed above is not one of admitted rows
  const int got = index.search(slot, f, q.data(), w.data(), n, k, idx.data(), dist.data(), scratch, true, seed,
                               gated ? &gate : nullptr);
  const auto ref = brute_force(store, n, dims, q.data(), w.data(), k, gated ? &gate : nullptr);
  ASSERT_EQ(static_cast<std::size_t>(got), ref.size());
  for (int j = 0; j < got; ++j) {
    ASSERT_EQ(idx[static_cast<std::size_t>(j)], ref[static_cast<std::size_t>(j)].second) << "rank " << j << " n " << n;
    ASSERT_EQ(dist[static_cast<std::size_t>(j)], ref[static_cast<std::size_t>(j)].first);
  }
}

TEST(CanonicalKnnResult, KeepsSmallestPairsInOrder) {
  std::uint32_t idx[3];
  double d[3];
  ilogmr::CanonicalKnnResult r(3, idx, d);
  const double ds[] = {5, 1, 3, 1, 0.5, 3};
  const std::uint32_t is[] = {0, 9, 2, 4, 7, 1};
  for (int i = 0; i < 6; ++i) r.addPoint(ds[i], is[i]);
  ASSERT_EQ(r.size(), 3);
  EXPECT_GT(r.worstDist(), 1.0);
  r.finish();
  EXPECT_EQ(idx[0], 7u);
  EXPECT_EQ(idx[1], 4u);  // tie at distance 1: lower index first
  EXPECT_EQ(idx[2], 9u);
}

TEST(CanonicalKnnResult, MatchesASortOfRandomPairsWithTies) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> dd(0, 30);  // many ties
  for (int cap : {1, 5, 64}) {
    std::vector<std::uint32_t> idx(static_cast<std::size_t>(cap));
    std::vector<double> d(static_cast<std::size_t>(cap));
    ilogmr::CanonicalKnnResult r(cap, idx.data(), d.data());
    std::vector<std::pair<double, std::uint32_t>> all;
    for (std::uint32_t i = 0; i < 500; ++i) {
      const double v = dd(rng);
      all.emplace_back(v, i);
      if (v < r.worstDist()) r.addPoint(v, i);
    }
    r.finish();
    std::sort(all.begin(), all.end());
    for (int j = 0; j < cap; ++j) {
      EXPECT_EQ(idx[static_cast<std::size_t>(j)], all[static_cast<std::size_t>(j)].second);
      EXPECT_EQ(d[static_cast<std::size_t>(j)], all[static_cast<std::size_t>(j)].first);
    }
  }
}

TEST(CanonicalKnnResult, NeverFullSortsWhatItHolds) {
  std::uint32_t idx[8];
  double d[8];
  ilogmr::CanonicalKnnResult r(8, idx, d);
  const double v[5] = {3.0, 1.0, 4.0, 1.0, 5.0};
  for (std::uint32_t i = 0; i < 5; ++i) r.addPoint(v[i], 10 - i);
  r.finish();
  ASSERT_EQ(r.size(), 5);
  const std::uint32_t want_idx[5] = {7, 9, 10, 8, 6};
  const double want_d[5] = {1.0, 1.0, 3.0, 4.0, 5.0};
  for (int j = 0; j < 5; ++j) {
    EXPECT_EQ(idx[j], want_idx[j]);
    EXPECT_EQ(d[j], want_d[j]);
  }
}

// sort_rows gives std::sort's order for distinct keys of every width (1 to 4 radix passes).
TEST(SortRows, MatchesStdSort) {
  std::mt19937_64 rng(11);
  for (std::uint32_t max_key : {0u, 1u, 255u, 256u, 70000u, 20000000u, 0xffffffffu}) {
    for (int n : {0, 1, 2, 7, 200, 500}) {
      if (static_cast<std::uint64_t>(n) > static_cast<std::uint64_t>(max_key) + 1) continue;
      std::vector<std::uint32_t> keys;
      std::uniform_int_distribution<std::uint32_t> u(0, max_key);
      while (static_cast<int>(keys.size()) < n) {
        const std::uint32_t x = u(rng);
        if (std::find(keys.begin(), keys.end(), x) == keys.end()) keys.push_back(x);
      }
      std::vector<std::uint32_t> want = keys, tmp(keys.size());
      std::sort(want.begin(), want.end());
      ilogmr::sort_rows(keys.data(), n, max_key, tmp.data());
      EXPECT_EQ(keys, want) << "max_key " << max_key << " n " << n;
    }
  }
}

class KdVsBruteForce : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(KdVsBruteForce, TreePlusTailEqualsBruteForce) {
  const int dim = std::get<0>(GetParam());
  const int k = std::get<1>(GetParam());
  const int stride = dim + 2;
  SampleStore store(stride, 20000);
  std::mt19937_64 rng(static_cast<std::uint64_t>(dim * 1000 + k));
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> row(static_cast<std::size_t>(stride));
  std::vector<int> all(static_cast<std::size_t>(dim));
  std::iota(all.begin(), all.end(), 0);
  std::vector<std::vector<int>> framings{all};
  if (dim > 2) framings.push_back({dim - 1, 0});
  NeighborIndex index(store, framings, 8);
  auto add = [&](int count) {
    for (int i = 0; i < count; ++i) {
      for (auto& v : row) v = g(rng) * 2.0;
      if (i % 7 == 0 && store.written() > 0) std::copy(store.row(0), store.row(0) + stride, row.begin());  // duplicates
      ASSERT_TRUE(store.append_unpublished(row.data()));
      index.append(row.data());
    }
    store.publish();
  };
  add(1);
  for (int f = 0; f < index.num_framings(); ++f) check_query(index, store, f, store.size(), k, rng, index.acquire());
  add(3000);
  index.rebuild(2000);  // tree over a prefix, brute force over [2000, 3001)
  for (int rep = 0; rep < 30; ++rep)
    for (int f = 0; f < index.num_framings(); ++f) {
      const int slot = index.acquire();
      ASSERT_EQ(index.slot_size(slot), 2000u);
      check_query(index, store, f, store.size(), k, rng, slot);
      index.release(slot);
    }
  index.rebuild(store.size());
  for (int rep = 0; rep < 30; ++rep)
    for (int f = 0; f < index.num_framings(); ++f) {
      const int slot = index.acquire();
      check_query(index, store, f, store.size(), k, rng, slot);
      index.release(slot);
    }
}

INSTANTIATE_TEST_SUITE_P(DimsAndK, KdVsBruteForce,
                         ::testing::Combine(::testing::Values(1, 2, 4, 8, 21), ::testing::Values(1, 10, 200)));

// Points along a smooth 21-D trajectory (a few sines of time, like a robot's joint positions,
// velocities and accelerations) with small jitter: the kd-tree must prune with its per-node
// boxes over all dimensions (a 20,000-point tree splits at most ~10 of the 21), visiting a
// small share of the points, and still return exactly the brute-force neighbours.
TEST(NeighborIndex, PrunesOnATrajectoryIn21Dims) {
  const int dim = 21, stride = dim + 2, k = 200;
  const std::size_t n = 20000;
  SampleStore store(stride, n);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<double> row(static_cast<std::size_t>(stride), 0.0);
  std::vector<int> all(static_cast<std::size_t>(dim));
  std::iota(all.begin(), all.end(), 0);
  NeighborIndex index(store, {all}, 32);
  auto trajectory = [&](double t, double* x) {
    for (int d = 0; d < dim; ++d) x[d] = std::sin(0.37 * (d % 7 + 1) * t + d) * (1.0 + 0.2 * (d / 7)) + g(rng);
  };
  for (std::size_t i = 0; i < n; ++i) {
    trajectory(0.01 * static_cast<double>(i), row.data());
    ASSERT_TRUE(store.append_unpublished(row.data()));
    index.append(row.data());
  }
  store.publish();
  index.rebuild(n);
  const std::vector<double> w(static_cast<std::size_t>(dim), 1.0);
  std::vector<double> q(static_cast<std::size_t>(dim));
  std::vector<std::uint32_t> idx(k);
  std::vector<double> dist(k);
  std::uniform_real_distribution<double> when(0.0, 0.01 * static_cast<double>(n));
  const int slot = index.acquire();
  for (int rep = 0; rep < 20; ++rep) {
    trajectory(when(rng), q.data());
    ilogmr::SearchScratch scratch;
    ASSERT_EQ(index.search(slot, 0, q.data(), w.data(), n, k, idx.data(), dist.data(), scratch), k);
    EXPECT_LT(scratch.visited, n / 4) << "query " << rep;
    const auto ref = brute_force(store, n, all, q.data(), w.data(), k);
    for (int j = 0; j < k; ++j) ASSERT_EQ(idx[static_cast<std::size_t>(j)], ref[static_cast<std::size_t>(j)].second);
  }
  index.release(slot);
}

// A gated search (Options::context_radius) where the metric barely weighs the context: the rows
// nearest the query in the metric belong to every context, the gate admits one context's. The tree
// enters no node whose box lies outside the gate, so it computes distances for fewer rows than lie
// within the gated k-th distance (without that pruning: 1,845 for the first query, 420 with it),
// and the neighbours are the brute force's among the admitted rows.
TEST(NeighborIndex, TheGatePrunesTheTree) {
  const int stride = 6, k = 200, contexts = 6;
  const std::size_t n = 12000;
  SampleStore store(stride, n);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<double> row(stride, 0.0);
  for (std::size_t i = 0; i < n; ++i) {  // per context (x2, x3) loops of the hand (x0, x1) around the origin
    const double t = 0.01 * static_cast<double>(i);
    const int c = static_cast<int>(i * contexts / n);
    row[0] = (0.3 + 0.1 * std::sin(0.05 * t)) * std::cos(t) + g(rng);
    row[1] = (0.3 + 0.1 * std::sin(0.05 * t)) * std::sin(t) + g(rng);
    row[2] = 0.4 * std::cos(c) + g(rng);
    row[3] = 0.4 * std::sin(c) + g(rng);
    ASSERT_TRUE(store.append_unpublished(row.data()));
  }
  store.publish();
  NeighborIndex index(store, {{0, 1, 2, 3}}, 32);
  for (std::size_t i = 0; i < n; ++i) index.append(store.row(i));
  index.rebuild(n);
  const std::vector<double> w{1.0, 1.0, 1e-3, 1e-3};
  std::vector<std::uint32_t> idx(k);
  std::vector<double> dist(k);
  ilogmr::ContextGate gate;
  gate.store = &store;
  gate.nd = 2;
  gate.dims[0] = 2;
  gate.dims[1] = 3;
  gate.r2 = 0.15 * 0.15;
  const int slot = index.acquire();
  for (int rep = 0; rep < 12; ++rep) {
    const double a = 0.7 * rep;
    const int c = rep % contexts;
    const std::vector<double> q{0.35 * std::cos(a), 0.35 * std::sin(a), 0.4 * std::cos(c), 0.4 * std::sin(c)};
    gate.q[0] = q[2];
    gate.q[1] = q[3];
    ilogmr::SearchScratch scratch;
    ASSERT_EQ(index.search(slot, 0, q.data(), w.data(), n, k, idx.data(), dist.data(), scratch, true,
                           std::numeric_limits<double>::max(), &gate),
              k);
    const auto ref = brute_force(store, n, {0, 1, 2, 3}, q.data(), w.data(), k, &gate);
    std::size_t within = 0;  // rows of any context within the gated k-th distance
    for (std::size_t i = 0; i < n; ++i)
      within += ilogmr::weighted_sq_distance(q.data(), store.row(i), index.framing(0).data(), w.data(), 4) <=
                ref.back().first;
    EXPECT_GT(within, 3u * k) << "query " << rep;  // the metric alone would visit these and more
    EXPECT_LT(scratch.visited, 3u * k) << "query " << rep;
    for (int j = 0; j < k; ++j) ASSERT_EQ(idx[static_cast<std::size_t>(j)], ref[static_cast<std::size_t>(j)].second);
  }
  index.release(slot);
}

TEST(NeighborIndex, EqualsBruteForceWhileTheWriterAppendsAndRebuilds) {
  const int dim = 4, stride = 6, k = 50;
  SampleStore store(stride, 1u << 16);
  NeighborIndex index(store, {{0, 1}, {2, 3}, {0, 1, 2, 3}}, 10);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<double> row(stride);
    for (int i = 0; i < 30000; ++i) {
      for (auto& v : row) v = g(rng);
      store.append_unpublished(row.data());
      index.append(row.data());
      store.publish();
      if (store.written() - index.indexed() > 256) index.rebuild(store.written());
    }
    done = true;
  });
  std::mt19937_64 rng(2);
  int queries = 0;
  while (!done.load() || queries < 50) {
    const int slot = index.acquire();
    const std::size_t n = store.size();  // read after pinning: n >= the trees' prefix
    ASSERT_GE(n, index.slot_size(slot));
    check_query(index, store, queries % 3, n, k, rng, slot);
    index.release(slot);
    ++queries;
  }
  writer.join();
  EXPECT_GT(queries, 50);
  (void)dim;
}

}  // namespace
