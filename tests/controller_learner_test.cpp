// The learner: insertion off the control thread, duplicates, deletions with a rebuilt model
// handed over by pointer swap (src/controller/learner.hpp).
#include "controller/learner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "controller/config.hpp"
#include "controller_test_util.hpp"

namespace {

using ilogmr::Model;
using ilogmr::Prediction;
using ilogmr::Status;
using ilogmr::controller::ControllerConfig;
using ilogmr::controller::Demo;
using ilogmr::controller::Learner;
using namespace std::chrono_literals;

ilogmr::Options options() {
  ControllerConfig c;
  c.model.num_neighbors = 40;
  c.model.capacity = 5000;
  return c.model;
}

ilogmr::demo_sample_t to_message(const Demo& d, int index) {
  ilogmr::demo_sample_t m{};
  m.demo_id = d.id;
  m.index = index;
  m.count = static_cast<std::int32_t>(d.samples.size());
  const auto& s = d.samples[static_cast<std::size_t>(index)];
  for (int k = 0; k < 8; ++k) m.state[k] = s.state[static_cast<std::size_t>(k)];
  m.velocity[0] = s.velocity[0];
  m.velocity[1] = s.velocity[1];
  return m;
}

// The query: a state of demonstration d's first sample.
std::array<double, 8> query_of(const Demo& d) { return d.samples[3].state; }

Prediction predict(Model& m, const std::array<double, 8>& x) {
  Prediction p;
  EXPECT_EQ(m.predict(x.data(), p), Status::kOk);
  return p;
}

TEST(Learner, BuildsTheInitialModelFromStoredDemos) {
  auto demos = ctltest::reach_demos(4, 50);
  Learner learner(options(), demos, 1000);
  EXPECT_EQ(learner.store_size(), 200);
  EXPECT_EQ(learner.demos(), 4);
  EXPECT_EQ(learner.counts().inserted, 200);
  Model* m = learner.control_model();
  ASSERT_NE(m, nullptr);
  EXPECT_FALSE(learner.swapped());
  EXPECT_EQ(m->size(), 200u);
}

TEST(Learner, RefusesNonFiniteStoredDataNamingTheDemo) {
  auto demos = ctltest::reach_demos(2, 10);
  demos[1].samples[4].velocity[0] = std::nan("");
  try {
    Learner learner(options(), demos, 10);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("demonstration 2"), std::string::npos) << what;
    EXPECT_NE(what.find("sample 4"), std::string::npos) << what;
  }
}

TEST(Learner, InsertsSamplesIgnoresDuplicatesAndMismatches) {
  Learner learner(options(), {}, 1000);
  learner.start();
  const Demo d = ctltest::reach_demo(9, {0.0, 0.75}, {-0.3, 1.05}, 30);
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(learner.submit_sample(to_message(d, i)));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(learner.submit_sample(to_message(d, i)));  // duplicates
  auto wrong_count = to_message(d, 7);
  wrong_count.count = 31;
  ASSERT_TRUE(learner.submit_sample(wrong_count));
  ASSERT_TRUE(learner.wait_idle(5s));
  EXPECT_EQ(learner.store_size(), 30);
  EXPECT_EQ(learner.demos(), 1);
  const auto c = learner.counts();
  EXPECT_EQ(c.inserted, 30);
  EXPECT_EQ(c.duplicates, 5);
  EXPECT_EQ(c.count_mismatch, 1);
  EXPECT_EQ(c.refused(), 6);
  EXPECT_EQ(learner.control_model()->size(), 30u) << "samples are visible to the control thread's model";
  learner.stop();
}

TEST(Learner, DeletionSwapsInAModelEqualToOneBuiltWithoutTheDemo) {
  auto demos = ctltest::reach_demos(6, 60);
  Learner learner(options(), demos, 1000);
  learner.start();
  Model* before = learner.control_model();
  const auto x = query_of(demos[2]);
  const Prediction p_before = predict(*before, x);

  learner.submit_delete(demos[2].id);
  learner.submit_delete(12345);  // unknown: counted, harmless
  ASSERT_TRUE(learner.wait_idle(10s));
  EXPECT_EQ(learner.store_size(), 300);
  EXPECT_EQ(learner.demos(), 5);

  Model* after = learner.control_model();
  EXPECT_TRUE(learner.swapped());
  EXPECT_NE(after, before);
  EXPECT_EQ(after->size(), 300u);
  // The reference: a model built from scratch from the other demonstrations, in id order.
  Model reference(options());
  for (const auto& d : demos) {
    if (d.id == demos[2].id) continue;
    for (const auto& s : d.samples) ASSERT_EQ(reference.insert(s.state.data(), s.velocity.data(), d.id), Status::kOk);
  }
  after->reset_warm_start();
  const Prediction p_after = predict(*after, x);
  const Prediction p_ref = predict(reference, x);
  EXPECT_EQ(p_after.mean[0], p_ref.mean[0]);
  EXPECT_EQ(p_after.mean[1], p_ref.mean[1]);
  EXPECT_TRUE(p_after.mean[0] != p_before.mean[0] || p_after.mean[1] != p_before.mean[1])
      << "forgetting the demonstration changed the prediction at its own state";

  // Late samples of the deleted demonstration are refused.
  ASSERT_TRUE(learner.submit_sample(to_message(demos[2], 0)));
  ASSERT_TRUE(learner.wait_idle(5s));
  EXPECT_EQ(learner.store_size(), 300);
  const auto c = learner.counts();
  EXPECT_EQ(c.deletions, 1);
  EXPECT_EQ(c.unknown_deletions, 1);
  EXPECT_EQ(c.rebuilds, 1);
  EXPECT_EQ(c.late, 1);
  EXPECT_EQ(c.swaps, 1);
  // The retired model is freed by the learner thread (within its 10 ms wake-up).
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(learner.control_model(), after);
  EXPECT_FALSE(learner.swapped());
  learner.stop();
}

TEST(Learner, DeletionsBeforeTheControlThreadLooksAreCollapsed) {
  auto demos = ctltest::reach_demos(5, 40);
  Learner learner(options(), demos, 1000);
  learner.start();
  Model* first = learner.control_model();
  for (int i = 0; i < 3; ++i) {
    learner.submit_delete(demos[static_cast<std::size_t>(i)].id);
    ASSERT_TRUE(learner.wait_idle(10s));  // one rebuild each, none taken over yet
  }
  EXPECT_EQ(learner.counts().rebuilds, 3);
  Model* now = learner.control_model();
  EXPECT_NE(now, first);
  EXPECT_EQ(now->size(), 80u) << "the control thread takes the newest model";
  EXPECT_EQ(learner.counts().swaps, 1);
  learner.stop();
}

// One extreme but plausible stored sample (hand x = 999 m, inside the +-1000 m bound) among
// ordinary reaches: it is kept (plausible), and every prediction stays usable (kOk, finite).
// How far it moves the other predictions is printed, not asserted: the global standardization
// spreads its scale over every sample (see the report of issue 13, item 1).
TEST(Learner, AnExtremePlausibleSampleKeepsPredictionsUsable) {
  ilogmr::Options o = options();
  o.num_neighbors = 100;
  auto demos = ctltest::reach_demos(8, 60);
  auto extreme = demos;
  extreme[2].samples[10].state[0] = 999.0;
  Learner clean(o, demos, 10);
  Learner spoilt(o, extreme, 10);
  ASSERT_EQ(spoilt.counts().implausible, 0) << "999 m is inside the bound: kept";
  ASSERT_EQ(spoilt.store_size(), clean.store_size());
  double max_diff = 0.0, sum_diff = 0.0, sum_speed = 0.0;
  int n = 0;
  for (const auto& d : demos) {
    for (std::size_t i = 0; i < d.samples.size(); i += 6) {
      const auto& x = d.samples[i].state;
      Prediction a, b;
      ASSERT_EQ(clean.control_model()->predict(x.data(), a), Status::kOk);
      ASSERT_EQ(spoilt.control_model()->predict(x.data(), b), Status::kOk);
      ASSERT_TRUE(std::isfinite(b.mean[0]) && std::isfinite(b.mean[1]));
      const double diff = std::hypot(a.mean[0] - b.mean[0], a.mean[1] - b.mean[1]);
      max_diff = std::max(max_diff, diff);
      sum_diff += diff;
      sum_speed += std::hypot(a.mean[0], a.mean[1]);
      ++n;
    }
  }
  std::printf(
      "extreme plausible sample (x = 999 m): %d predictions, mean |dv| %.4f m/s, max |dv| %.4f m/s, "
      "mean |v| without it %.4f m/s\n",
      n, sum_diff / n, max_diff, sum_speed / n);
}

TEST(Learner, BoundedQueueRefusesWhenFull) {
  Learner learner(options(), {}, 3);  // not started: nothing drains the queue
  const Demo d = ctltest::reach_demo(1, {0.0, 0.75}, {0.3, 1.05}, 10);
  int accepted = 0;
  for (int i = 0; i < 10; ++i) accepted += learner.submit_sample(to_message(d, i)) ? 1 : 0;
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(learner.counts().queue_full, 7);
}

TEST(Learner, ConcurrentInsertsWhileTheControlThreadPredicts) {
  auto demos = ctltest::reach_demos(4, 50);
  Learner learner(options(), demos, 100000);
  learner.start();
  std::atomic<bool> done{false};
  std::atomic<std::int64_t> predictions{0};
  std::int64_t failures = 0;
  std::thread control([&] {
    Prediction p;
    const auto x = query_of(demos[0]);
    while (!done) {
      Model* m = learner.control_model();
      if (m->predict(x.data(), p) != Status::kOk || !std::isfinite(p.mean[0])) ++failures;
      ++predictions;
    }
  });
  // Counts, not time: the control thread must be predicting before the first insert and must
  // keep predicting on the swapped-in models after the last one, however slow the machine.
  const auto wait_for_predictions = [&](std::int64_t target) {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (predictions.load() < target && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
    return predictions.load() >= target;
  };
  ASSERT_TRUE(wait_for_predictions(1));
  const auto more = ctltest::reach_demos(8, 100, 99);
  for (const auto& d : more) {
    Demo renamed = d;
    renamed.id = d.id + 100;
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(learner.submit_sample(to_message(renamed, i)));
    if (d.id == 3) learner.submit_delete(demos[1].id);
  }
  ASSERT_TRUE(learner.wait_idle(20s));
  const bool kept_predicting = wait_for_predictions(predictions.load() + 10);
  done = true;
  control.join();
  EXPECT_TRUE(kept_predicting);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(learner.store_size(), 150 + 800);
  EXPECT_EQ(learner.demos(), 3 + 8);
  learner.stop();
}

}  // namespace
