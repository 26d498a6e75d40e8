// predict() must not allocate. The malloc family is replaced in this binary (ilogmr::counting_malloc, via
// alloc_guard.hpp), which also sees operator new, Eigen's aligned_malloc and nanoflann's containers.
#define EIGEN_RUNTIME_NO_MALLOC
#include <cstdlib>
#define eigen_assert(x)     \
  do {                      \
    if (!(x)) std::abort(); \
  } while (false)
#include <Eigen/Core>

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "alloc_guard.hpp"
#include "ilogmr/model.hpp"

namespace {

using ilogmr::Model;
using ilogmr::Options;
using ilogmr::Prediction;
using ilogmr::Status;
using ilogmr::test::AllocGuard;

// 20 noisy demonstrations of trajectories in the paper's 8-D arm state.
void fill_arm(Model& m, int demos, int steps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::normal_distribution<double> g(0.0, 0.002);
  for (int d = 0; d < demos; ++d) {
    const double start[2] = {u(rng), u(rng)};
    const double obj[2] = {0.6 + u(rng), 0.6 + u(rng)};
    for (int i = 0; i < steps; ++i) {
      const double s = i / static_cast<double>(steps);
      const double hand[2] = {start[0] + 0.2 * std::sin(6.28 * s) + g(rng), start[1] - 0.3 * s + g(rng)};
      const double x[8] = {hand[0] - start[0], hand[1] - start[1], hand[0], hand[1],
                           hand[0] - obj[0],   hand[1] - obj[1],   obj[0],  obj[1]};
      const double y[2] = {0.2 * 6.28 * std::cos(6.28 * s), -0.3};
      ASSERT_EQ(m.insert(x, y), Status::kOk);
    }
  }
}

TEST(AllocGuard, CountsAnAllocationInsideTheGuardedRegion) {
  std::size_t n = 0;
  {
    AllocGuard guard;
    auto p = std::make_unique<int>(3);
    std::vector<double> v(100);
    Eigen::internal::set_is_malloc_allowed(true);
    Eigen::MatrixXd mtx(20, 20);
    n = guard.count();
    (void)p;
  }
  EXPECT_GE(n, 3u);
  {
    AllocGuard guard;
    int stack_only[4] = {1, 2, 3, 4};
    EXPECT_EQ(guard.count(), 0u);
    (void)stack_only;
  }
}

TEST(AllocGuardDeathTest, EigenRuntimeNoMallocFiresOnATemporary) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(30, 30), b = Eigen::MatrixXd::Random(30, 30);
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd c = a * b;  // a heap temporary: must trip the guard
        (void)c;
      },
      "");
  Eigen::internal::set_is_malloc_allowed(true);
}

class ModelAllocConditioning : public ::testing::TestWithParam<ilogmr::Conditioning> {};

TEST_P(ModelAllocConditioning, PredictNeverAllocatesWithThreeFramings) {
  Options o;
  o.state_dim = 8;
  o.output_dim = 2;
  o.conditioning = GetParam();
  o.framings = {{0, 1, 6, 7}, {2, 3, 6, 7}, {4, 5, 6, 7}};
  o.num_neighbors = 200;
  o.num_components = 3;
  o.stable_end = true;  // the arm's per-framing corrections (with kFramingOwnDims they act)
  o.path_attraction = true;
  o.local_speed_cap = true;
  o.bounded_extrapolation = true;
  o.state_unit = 0.222;
  o.output_unit = 0.177;
  o.brute_force_tail = 500;  // leaves a tail after the last rebuild: both search paths run
  Model m(o);
  fill_arm(m, 20, 300, 1);
  Prediction p;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 0.05);
  double x[8];
  for (int i = 0; i < 20; ++i) {  // warm-up
    for (int k = 0; k < 8; ++k) x[k] = g(rng);
    ASSERT_EQ(m.predict(x, p), Status::kOk);
  }
  std::size_t allocs = 0;
  int ok = 0;
  {
    AllocGuard guard;
    Eigen::internal::set_is_malloc_allowed(false);
    for (int i = 0; i < 300; ++i) {
      for (int k = 0; k < 8; ++k) x[k] = (i % 2 ? 0.3 : -0.1) + g(rng);
      ok += m.predict(x, p) == Status::kOk;
      ok += m.predict_single_framing(x, i % 3, p) == Status::kOk;
    }
    double bad[8] = {NAN};
    m.predict(bad, p);
    std::size_t idx[10];
    m.neighbors(x, 0, idx, nullptr, 10);
    Eigen::internal::set_is_malloc_allowed(true);
    allocs = guard.count();
  }
  EXPECT_EQ(ok, 600);
  EXPECT_EQ(allocs, 0u);
  EXPECT_EQ(p.num_framings, 3);
}

INSTANTIATE_TEST_SUITE_P(Conditioning, ModelAllocConditioning,
                         ::testing::Values(ilogmr::Conditioning::kFramingOwnDims, ilogmr::Conditioning::kAllDims));

// SARCOS-sized (21-D in, 7-D out) predictions of `o`: zero allocations over 60 calls.
void expect_no_allocation_21d(const Options& o) {
  Model m(o);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(21), y(7);
  for (int i = 0; i < 5000; ++i) {
    for (auto& v : x) v = g(rng);
    for (int j = 0; j < 7; ++j)
      y[static_cast<std::size_t>(j)] =
          x[static_cast<std::size_t>(j)] * x[static_cast<std::size_t>(j + 7)] + x[static_cast<std::size_t>(j + 14)];
    ASSERT_EQ(m.insert(x.data(), y.data()), Status::kOk);
  }
  Prediction p;
  for (int i = 0; i < 5; ++i) {
    for (auto& v : x) v = g(rng);
    ASSERT_EQ(m.predict(x.data(), p), Status::kOk);
  }
  std::size_t allocs = 0;
  int ok = 0;
  {
    AllocGuard guard;
    Eigen::internal::set_is_malloc_allowed(false);
    for (int i = 0; i < 60; ++i) {
      for (auto& v : x) v = g(rng);
      ok += m.predict(x.data(), p) == Status::kOk;
    }
    Eigen::internal::set_is_malloc_allowed(true);
    allocs = guard.count();
  }
  EXPECT_EQ(ok, 60);
  EXPECT_EQ(allocs, 0u);
}

TEST(ModelAlloc, PredictNeverAllocatesInHighDimensions) {
  // One 21-D framing (SARCOS-sized): the kNN takes the packed scan, EM runs in 28-D.
  Options o;
  o.state_dim = 21;
  o.output_dim = 7;
  o.num_neighbors = 200;
  o.num_components = 2;
  o.brute_force_tail = 700;
  expect_no_allocation_21d(o);
  // Many framings at M = 1 (fitted in closed form), each regressing on all 21 inputs, equally weighed
  // (power 0, E_f not computed): the kind of model ilogmr-sarcos's input groups are.
  o.framings = {
      {0, 1, 2, 3, 4, 5, 6},   {7, 8, 9, 10, 11, 12, 13}, {14, 15, 16, 17, 18, 19, 20}, {0, 2, 4, 6, 8, 10, 12},
      {1, 3, 5, 7, 9, 11, 13}, {14, 16, 18, 20},          {0, 7, 14, 1, 8, 15},         {}};
  for (int d = 0; d < 21; ++d) o.framings.back().push_back(d);
  ASSERT_EQ(static_cast<int>(o.framings.size()), ilogmr::kMaxFramings);
  o.conditioning = ilogmr::Conditioning::kAllDims;
  o.framing_weight_power = 0.0;
  o.num_components = 1;
  expect_no_allocation_21d(o);
}

TEST(ModelAlloc, InsertMayAllocateAndTheCounterSeesIt) {
  // The writer side is allowed to allocate (chunks, tree rebuilds): the counter must see it,
  // which shows that allocations inside the library are visible to the guard.
  Options o;
  o.state_dim = 8;
  o.output_dim = 2;
  o.brute_force_tail = 10;
  Model m(o);
  std::size_t allocs = 0;
  {
    AllocGuard guard;
    const double x[8] = {1, 2, 3, 4, 5, 6, 7, 8}, y[2] = {1, 2};
    for (int i = 0; i < 20; ++i) m.insert(x, y);
    allocs = guard.count();
  }
  EXPECT_GT(allocs, 0u);
}

}  // namespace
