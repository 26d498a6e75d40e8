// The task-space recorder (tools/recorder/task_recorder.hpp) in-process over memq://: the
// task_state_t stream between BEGIN and END becomes one stored demonstration of points with the
// controlled point's velocity, published as task_sample_t after its COMMITTED event; states of
// another dim are refused and counted; a reset during a demonstration refuses it.
#include "recorder/task_recorder.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/task_sample_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/channels.hpp"

namespace {

namespace channels = ilogmr::channels;

struct Samples {
  int count = 0;
  void on(const lcm::ReceiveBuffer*, const std::string&) { ++count; }
};

void event(lcm::LCM& lcm, int type) {
  ilogmr::demo_event_t e{};
  e.type = type;
  lcm.publish(channels::kDemoEvent, &e);
}

void state(lcm::LCM& lcm, std::int64_t seq, double x, int dim = 3, std::int64_t episode = 0) {
  ilogmr::task_state_t s{};
  s.utime = 1'000'000 + seq * 10'000;
  s.seq = seq;
  s.episode_id = episode;
  s.dim = dim;
  s.num_points = 4;
  const double pts[12] = {x, 0.0, 0.6, 0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0.3, 0.3, 0.1};
  for (int i = 0; i < 12; ++i) s.position[i] = pts[i];
  for (int i = 0; i < 4; ++i) s.valid[i] = 1;
  lcm.publish(channels::kTaskState, &s);
}

TEST(TaskRecorder, RecordsADemonstrationOfPointsAndPublishesItsSamples) {
  const std::string path = ::testing::TempDir() + "/task_recorder_test.db";
  std::filesystem::remove(path);
  const auto space = ilogmr::task::load_task_space(std::string(ILOGMR_TASK_SPACES_DIR) + "/hand3d.json");
  lcm::LCM lcm("memq://");
  ilogmr::store::DemoStore store(path, false, space);
  ilogmr::recorder::TaskRecorderOptions o;
  o.publish_rate_hz = 0.0;
  ilogmr::recorder::TaskRecorder rec(lcm, store, space, o);
  Samples samples;
  lcm.subscribe(channels::kTaskSample, &Samples::on, &samples);
  const auto pump = [&] {
    while (lcm.handleTimeout(10) > 0) {
    }
  };
  event(lcm, ilogmr::demo_event_t::BEGIN);
  pump();
  for (int k = 0; k < 20; ++k) {
    state(lcm, k, 0.002 * k);
    pump();
  }
  state(lcm, 20, 0.0, /*dim=*/2);  // refused: another dim
  pump();
  event(lcm, ilogmr::demo_event_t::END);
  pump();
  EXPECT_EQ(rec.stats().committed, 1);
  EXPECT_EQ(rec.stats().rejected_state, 1);
  EXPECT_EQ(samples.count, 19);
  const auto all = store.load_all_points();
  ASSERT_EQ(all.size(), 1u);
  ASSERT_EQ(all[0].second.size(), 19u);
  EXPECT_NEAR(all[0].second[5].velocity[0], 0.2, 1e-9) << "0.002 m per 10 ms";
  EXPECT_EQ(all[0].second[5].position[11], 0.1) << "the cup's z";

  event(lcm, ilogmr::demo_event_t::BEGIN);
  pump();
  state(lcm, 30, 0.0);
  state(lcm, 31, 0.0, 3, /*episode=*/1);  // a reset under the demonstration
  pump();
  event(lcm, ilogmr::demo_event_t::END);
  pump();
  EXPECT_EQ(rec.stats().committed, 1);
  EXPECT_EQ(rec.stats().refused, 1);
  std::filesystem::remove(path);
}

}  // namespace
