// The controller in-process over memq:// against a synthetic state stream published by the test:
// commands answer states, watchdog, bad messages, modes, learning and forgetting, limits, and
// allocation-free ticks (src/controller/control_loop.hpp).
#include "controller/control_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <thread>

#include "controller/alloc_counter.hpp"
#include "controller_test_util.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"

namespace {

using ilogmr::controller_mode_t;
using ilogmr::demo_event_t;
using ilogmr::velocity_command_t;
using ilogmr::controller::Controller;
using ilogmr::controller::ControllerConfig;
using ilogmr::controller::Demo;
namespace channels = ilogmr::channels;
using namespace std::chrono_literals;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const std::array<double, 2> kObject = ilogmr::scene::region_center(ilogmr::scene::Region::kUpperLeft);
const std::array<double, 2> kStart = ilogmr::scene::kCenter;

ControllerConfig config(int mode = controller_mode_t::REPRODUCE) {
  ControllerConfig c;
  c.url = "memq://";
  c.rate_hz = 200.0;
  c.initial_mode = mode;
  c.model.num_neighbors = 60;
  c.model.capacity = 20000;
  return c;
}

void send_mode(lcm::LCM& lcm, int mode) {
  ilogmr::controller_mode_t m{};
  m.mode = mode;
  ctltest::publish(lcm, channels::kMode, m);
}

void send_event(lcm::LCM& lcm, int type, std::int64_t id = -1) {
  demo_event_t e{};
  e.type = type;
  e.demo_id = id;
  ctltest::publish(lcm, channels::kDemoEvent, e);
}

// Publishes states from its own thread at rate_hz until stopped; the hand stays at `hand`.
class StateStream {
 public:
  StateStream(lcm::LCM& lcm, double rate_hz, std::array<double, 2> hand = kStart, std::int64_t first_seq = 0)
      : lcm_(lcm), period_(std::chrono::duration<double>(1.0 / rate_hz)), hand_(hand), seq_(first_seq) {}
  ~StateStream() { stop(); }
  void start() {
    running_ = true;
    thread_ = std::thread([this] {
      auto next = std::chrono::steady_clock::now();
      while (running_) {
        ctltest::publish(lcm_, channels::kState, ctltest::make_state(seq_++, hand_, kStart, kObject));
        published_ = seq_.load();
        next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period_);
        std::this_thread::sleep_until(next);
      }
    });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::int64_t next_seq() const { return seq_; }
  std::int64_t published() const { return published_; }

 private:
  lcm::LCM& lcm_;
  std::chrono::duration<double> period_;
  std::array<double, 2> hand_;
  std::atomic<std::int64_t> seq_;
  std::atomic<std::int64_t> published_{0};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

bool is_zero(const velocity_command_t& c) { return c.velocity[0] == 0.0 && c.velocity[1] == 0.0; }

TEST(ControllerLoop, CommandsAnswerStatesTowardsTheDemonstratedGoal) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  // Reach demonstrations towards objects in the upper-left corner only.
  std::vector<Demo> demos;
  for (int i = 0; i < 10; ++i) {
    demos.push_back(ctltest::reach_demo(i + 1, {kStart[0] + 0.01 * (i - 5), kStart[1] + 0.005 * i},
                                        {kObject[0] + 0.01 * (i % 3), kObject[1] - 0.01 * (i % 2)}, 100));
  }
  Controller ctl(config(), demos);
  ctl.start(lcm, true);
  StateStream states(lcm, 200.0);
  states.start();
  ASSERT_TRUE(out.wait([&] { return out.commands_locked().size() >= 50; }, 60s));
  states.stop();
  ctl.stop();
  while (lcm.handleTimeout(50) > 0) {
  }  // the controller handled this memq:// instance; dispatch what it published last

  const auto commands = out.commands();
  std::int64_t valid = 0;
  std::set<std::int64_t> seqs;
  for (const auto& c : commands) {
    if ((c.flags & velocity_command_t::FLAG_SHUTDOWN) != 0) continue;
    if ((c.flags & velocity_command_t::FLAG_STALE) != 0) continue;  // before the first state
    ASSERT_TRUE(c.flags & velocity_command_t::FLAG_VALID) << c.flags;
    ++valid;
    EXPECT_GE(c.state_seq, 0);
    EXPECT_LT(c.state_seq, states.next_seq());
    seqs.insert(c.state_seq);
    // The demonstrations head for the object: so must the command. (Within 30 degrees: the arm's
    // path attraction also steers towards the nearest demonstrated paths, whose starts lie up to
    // 5 cm beside kStart: 23.4 degrees off at cf020b3, 25.3 since the gated search ranks the local
    // samples by the hand's offsets alone (src/ilogmr/README.md#units); without path attraction
    // the command points at the object.)
    const double to[2] = {kObject[0] - kStart[0], kObject[1] - kStart[1]};
    const double cosine = (c.velocity[0] * to[0] + c.velocity[1] * to[1]) /
                          (std::hypot(c.velocity[0], c.velocity[1]) * std::hypot(to[0], to[1]));
    EXPECT_GT(cosine, std::cos(30.0 * M_PI / 180.0));
    EXPECT_LE(std::hypot(c.velocity[0], c.velocity[1]), ilogmr::scene::kMaxHandSpeed + 1e-12);
    EXPECT_GT(c.covariance[0], 0.0);
    EXPECT_GT(c.covariance[3], 0.0);
    EXPECT_NEAR(c.covariance[1], c.covariance[2], 1e-12);
  }
  EXPECT_GE(valid, 40);
  EXPECT_GT(seqs.size(), 10u) << "commands follow the state stream";
  ASSERT_FALSE(commands.empty());
  EXPECT_EQ(commands.back().flags, velocity_command_t::FLAG_SHUTDOWN) << "the last command is the final zero";
  EXPECT_TRUE(is_zero(commands.back()));
  const auto st = out.last_status();
  EXPECT_EQ(st.store_size, 1000);
  EXPECT_EQ(st.demos, 10);
  EXPECT_EQ(st.num_framings, 3);
  EXPECT_NEAR(st.framing_weight[0] + st.framing_weight[1] + st.framing_weight[2], 1.0, 1e-9);
  EXPECT_EQ(st.mode, controller_mode_t::REPRODUCE);
  EXPECT_GT(st.ticks, 0);
}

TEST(ControllerLoop, WatchdogZeroesWithinBoundedTimeAndResumes) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  Controller ctl(config(), ctltest::reach_demos(8, 60));
  ctl.start(lcm, true);
  StateStream states(lcm, 200.0);
  states.start();
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return c.size() > 20 && (c.back().flags & velocity_command_t::FLAG_VALID);
      },
      60s));
  ASSERT_TRUE(out.wait([&] { return !out.statuses_locked().empty() && !out.statuses_locked().back().stale; }, 60s));

  // States stop: a zero FLAG_STALE command follows within the watchdog window (3 periods = 15 ms):
  // counted in ticks, not in milliseconds, so that a loaded machine cannot fail it. After the answer
  // to the last state, at most the ticks of the window (3, and one late for its deadline) predict
  // from it; the time is printed.
  states.stop();
  const auto t_stop = std::chrono::steady_clock::now();
  const std::int64_t last_seq = states.next_seq() - 1;
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_STALE);
      },
      60s));
  const double latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_stop).count();
  std::printf("stale command %.1f ms after the last state (watchdog 15 ms; printed, not asserted)\n", latency_ms);
  {
    const auto c = out.commands();
    EXPECT_TRUE(is_zero(c.back()));
    EXPECT_EQ(c.back().state_seq, -1);
    std::size_t i = 0, from_last = 0;
    while (i < c.size() && c[i].state_seq != last_seq) ++i;
    for (; i < c.size() && !(c[i].flags & velocity_command_t::FLAG_STALE); ++i) ++from_last;
    EXPECT_LE(from_last, 5u) << "commands from the last state " << last_seq << " before the watchdog fired";
  }
  ASSERT_TRUE(out.wait([&] { return !out.statuses_locked().empty() && out.statuses_locked().back().stale; }, 60s))
      << "status reports stale";
  // Stays zero while stale: the next 5 ticks too.
  const std::size_t n_stale = out.num_commands();
  ASSERT_TRUE(out.wait([&] { return out.commands_locked().size() >= n_stale + 5; }, 60s));
  {
    const auto c = out.commands();
    for (std::size_t i = n_stale - 1; i < c.size(); ++i) {
      EXPECT_TRUE(c[i].flags & velocity_command_t::FLAG_STALE) << i;
      EXPECT_TRUE(is_zero(c[i])) << i;
    }
  }

  // States return: valid commands resume.
  StateStream again(lcm, 200.0, kStart, states.next_seq());
  again.start();
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_VALID) &&
               c.back().state_seq >= states.next_seq();
      },
      60s));
  ASSERT_TRUE(out.wait([&] { return !out.statuses_locked().back().stale; }, 60s));
  again.stop();
  ctl.stop();
}

TEST(ControllerLoop, ARestartedStateSourceIsFollowedAfterGoingStale) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  Controller ctl(config(), ctltest::reach_demos(8, 60));
  ctl.start(lcm, true);
  StateStream first(lcm, 200.0, kStart, 5000);
  first.start();
  ASSERT_TRUE(out.wait([&] { return out.commands_locked().size() > 10; }, 60s));
  first.stop();
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_STALE);
      },
      60s));
  // The source restarts from seq 0: older than anything seen, followed once stale.
  StateStream restarted(lcm, 200.0, kStart, 0);
  restarted.start();
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_VALID) && c.back().state_seq < 5000;
      },
      60s));
  restarted.stop();
  ctl.stop();
  EXPECT_EQ(ctl.summary().io.resyncs, 1);
}

TEST(ControllerLoop, BadMessagesAreCountedPerReasonAndNeverCommanded) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  ControllerConfig cfg = config();
  cfg.watchdog_ms = 5000;  // keep the good state fresh while bad ones arrive
  Controller ctl(cfg, ctltest::reach_demos(8, 60));
  ctl.start(lcm, true);

  // Good states 0..9 then a mix of bad ones; the bad ones carry seq >= 1000 so that a command
  // answering one would show.
  for (int i = 0; i < 10; ++i) ctltest::publish(lcm, channels::kState, ctltest::make_state(i, kStart, kStart, kObject));
  auto nan_state = ctltest::make_state(1000, {kNaN, 0.7}, kStart, kObject);
  auto inf_state = ctltest::make_state(1001, kStart, kStart, kObject);
  inf_state.object[1] = kInf;
  auto joints_state = ctltest::make_state(1002, kStart, kStart, kObject);
  joints_state.num_joints = 7;
  auto joint_nan = ctltest::make_state(1003, kStart, kStart, kObject);
  joint_nan.joint_velocity[1] = kNaN;
  for (const auto& s : {nan_state, inf_state, joint_nan}) ctltest::publish(lcm, channels::kState, s);  // 3 nonfinite
  ctltest::publish(lcm, channels::kState, joints_state);                                               // 1 size
  ctltest::publish(lcm, channels::kState, ctltest::make_state(9, kStart, kStart, kObject));            // repeated
  ctltest::publish(lcm, channels::kState, ctltest::make_state(3, kStart, kStart, kObject));            // out of order
  ctltest::publish(lcm, channels::kState, ctltest::make_state(5, kStart, kStart, kObject));            // out of order
  auto bytes = ctltest::encode(ctltest::make_state(1004, kStart, kStart, kObject));
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(7);
  std::vector<std::uint8_t> shorter(bytes.begin(), bytes.end() - 3);
  std::vector<std::uint8_t> garbage(300);
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 37 + 11);
  for (const auto* b : {&longer, &shorter, &garbage}) {  // 3 decode
    lcm.publish(channels::kState, b->data(), static_cast<unsigned int>(b->size()));
  }
  lcm.publish(channels::kState, "x", 1);  // 1 decode
  // Bad messages on the other channels.
  lcm.publish(channels::kMode, garbage.data(), 50);  // decode
  send_mode(lcm, 17);                                // size (no such mode)
  send_event(lcm, 99, 1);                            // size (no such event)
  ilogmr::demo_sample_t sample{};
  sample.demo_id = 50;
  sample.index = 3;
  sample.count = 2;                                  // index beyond count
  ctltest::publish(lcm, channels::kSample, sample);  // size
  sample.index = 0;
  sample.state[2] = kInf;
  ctltest::publish(lcm, channels::kSample, sample);     // nonfinite
  lcm.publish(channels::kSample, garbage.data(), 120);  // decode
  // Then good states again.
  for (int i = 10; i < 20; ++i)
    ctltest::publish(lcm, channels::kState, ctltest::make_state(i, kStart, kStart, kObject));

  ASSERT_TRUE(out.wait(
      [&] {
        const auto& s = out.statuses_locked();
        return !s.empty() && s.back().rejected_decode == 6 && s.back().rejected_out_of_order == 2;
      },
      60s));
  ASSERT_TRUE(
      out.wait([&] { return !out.commands_locked().empty() && out.commands_locked().back().state_seq == 19; }, 60s));
  ctl.stop();
  const auto st = out.last_status();
  EXPECT_EQ(st.rejected_decode, 6);
  EXPECT_EQ(st.rejected_nonfinite, 4);
  EXPECT_EQ(st.rejected_size, 4);
  EXPECT_EQ(st.rejected_repeated, 1);
  EXPECT_EQ(st.rejected_out_of_order, 2);
  EXPECT_EQ(st.rejected_samples, 0);
  EXPECT_EQ(st.store_size, 480) << "no bad sample was learned";
  EXPECT_EQ(st.mode, controller_mode_t::REPRODUCE) << "no bad mode was applied";
  const auto summary = ctl.summary();
  EXPECT_EQ(summary.io.states, 20);
  for (const auto& c : out.commands()) {
    EXPECT_LT(c.state_seq, 20) << "a refused state was commanded";
    EXPECT_TRUE(std::isfinite(c.velocity[0]) && std::isfinite(c.velocity[1]));
  }
}

TEST(ControllerLoop, ModesKeepTheControllerSilentWhileIdleOrTeaching) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  Controller ctl(config(controller_mode_t::IDLE), ctltest::reach_demos(8, 60));
  ctl.start(lcm, true);
  StateStream states(lcm, 200.0);
  states.start();
  auto wait_mode = [&](int mode) {
    return out.wait([&] { return !out.statuses_locked().empty() && out.statuses_locked().back().mode == mode; }, 60s);
  };
  auto silent_for = [&](std::chrono::milliseconds d) {
    // A command of a tick before the switch may still be queued when the status with the new mode
    // is published; the I/O thread publishes every queued command before the next status.
    const std::size_t n_status = out.statuses().size();
    if (!out.wait([&] { return out.statuses_locked().size() > n_status; }, 60s)) return false;
    const std::size_t n = out.num_commands();
    std::this_thread::sleep_for(d);
    return out.num_commands() == n;
  };
  auto commanding = [&] {
    const std::size_t n = out.num_commands();
    return out.wait([&] { return out.commands_locked().size() >= n + 10; }, 60s);
  };

  ASSERT_TRUE(wait_mode(controller_mode_t::IDLE));
  EXPECT_TRUE(silent_for(200ms)) << "idle publishes nothing";
  EXPECT_EQ(out.num_commands(), 0u);

  send_mode(lcm, controller_mode_t::REPRODUCE);
  ASSERT_TRUE(wait_mode(controller_mode_t::REPRODUCE));
  EXPECT_TRUE(commanding());

  send_event(lcm, demo_event_t::BEGIN);  // a demonstration starts: TEACH automatically
  ASSERT_TRUE(wait_mode(controller_mode_t::TEACH));
  EXPECT_TRUE(silent_for(200ms)) << "teach publishes nothing";

  send_event(lcm, demo_event_t::END);  // back to the mode before it
  ASSERT_TRUE(wait_mode(controller_mode_t::REPRODUCE));
  EXPECT_TRUE(commanding());

  send_event(lcm, demo_event_t::BEGIN);
  ASSERT_TRUE(wait_mode(controller_mode_t::TEACH));
  send_event(lcm, demo_event_t::CANCEL);
  ASSERT_TRUE(wait_mode(controller_mode_t::REPRODUCE));

  send_mode(lcm, controller_mode_t::IDLE);
  ASSERT_TRUE(wait_mode(controller_mode_t::IDLE));
  EXPECT_TRUE(silent_for(200ms));
  send_event(lcm, demo_event_t::BEGIN);
  ASSERT_TRUE(wait_mode(controller_mode_t::TEACH));
  send_event(lcm, demo_event_t::END);
  ASSERT_TRUE(wait_mode(controller_mode_t::IDLE)) << "END restores idle, not reproduce";
  EXPECT_TRUE(silent_for(100ms));
  states.stop();
  ctl.stop();
}

TEST(ControllerLoop, LearnsSamplesAtOnceAndForgetsDeletedDemos) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  Controller ctl(config(), {});
  ctl.start(lcm, true);
  StateStream states(lcm, 200.0);
  states.start();
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_NO_DATA);
      },
      60s))
      << "an empty model commands zero with FLAG_NO_DATA";
  EXPECT_TRUE(is_zero(out.commands().back()));

  const auto demos = ctltest::reach_demos(6, 50);
  for (const auto& d : demos) {
    demo_event_t committed{};  // as the recorder does: only committed demonstrations are learned
    committed.type = demo_event_t::COMMITTED;
    committed.demo_id = d.id;
    committed.count = 50;
    ctltest::publish(lcm, channels::kDemoEvent, committed);
    for (int i = 0; i < 50; ++i) {
      ilogmr::demo_sample_t m{};
      m.demo_id = d.id;
      m.index = i;
      m.count = 50;
      for (int k = 0; k < 8; ++k)
        m.state[k] = d.samples[static_cast<std::size_t>(i)].state[static_cast<std::size_t>(k)];
      m.velocity[0] = d.samples[static_cast<std::size_t>(i)].velocity[0];
      m.velocity[1] = d.samples[static_cast<std::size_t>(i)].velocity[1];
      ctltest::publish(lcm, channels::kSample, m);
      if (d.id == 1 && i < 10) ctltest::publish(lcm, channels::kSample, m);  // duplicates
    }
  }
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& s = out.statuses_locked();
        return !s.empty() && s.back().store_size == 300 && s.back().demos == 6;
      },
      60s));
  EXPECT_EQ(out.last_status().rejected_samples, 10) << "duplicates ignored and counted";
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& c = out.commands_locked();
        return !c.empty() && (c.back().flags & velocity_command_t::FLAG_VALID);
      },
      60s))
      << "learned samples are used at once";

  send_event(lcm, demo_event_t::DELETED, 2);
  send_event(lcm, demo_event_t::DELETED, 4);
  ASSERT_TRUE(out.wait(
      [&] {
        const auto& s = out.statuses_locked();
        return !s.empty() && s.back().store_size == 200 && s.back().demos == 4;
      },
      60s));
  ASSERT_TRUE(out.wait([&] { return ctl.summary().learner.swaps >= 1; }, 60s))
      << "the control thread took the fresh model";
  const std::size_t n = out.num_commands();
  ASSERT_TRUE(out.wait([&] { return out.commands_locked().size() >= n + 5; }, 60s));
  EXPECT_TRUE(out.commands().back().flags & velocity_command_t::FLAG_VALID);
  states.stop();
  ctl.stop();
  const auto s = ctl.summary();
  EXPECT_EQ(s.learner.deletions, 2);
  EXPECT_EQ(s.learner.duplicates, 10);
  EXPECT_EQ(s.store_size, 200);
}

TEST(ControllerLoop, LimitsClampFastDemonstrationsAndTheWorkspace) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  // Demonstrations that move right at 1.5 m/s (above the 0.6 m/s limit, below the 3 x limit samples may have),
  // everywhere in the scene.
  std::vector<Demo> demos;
  for (int d = 0; d < 4; ++d) {
    Demo demo;
    demo.id = d + 1;
    for (int i = 0; i < 100; ++i) {
      const double hand[2] = {-0.7 + 0.015 * i, 0.5 + 0.1 * d};
      ilogmr::store::Sample s;
      const auto x = ilogmr::arm::make_state(hand, kStart.data(), kObject.data());
      std::copy(x.begin(), x.end(), s.state.begin());
      s.velocity = {1.5, 0.0};
      demo.samples.push_back(s);
    }
    demos.push_back(demo);
  }
  ControllerConfig cfg = config();
  Controller ctl(cfg, demos);
  ctl.start(lcm, true);
  {
    StateStream inside(lcm, 200.0, {0.0, 0.7});
    inside.start();
    ASSERT_TRUE(out.wait([&] { return out.commands_locked().size() >= 20; }, 60s));
    inside.stop();
    const auto c = out.commands().back();
    EXPECT_TRUE(c.flags & velocity_command_t::FLAG_CLAMPED);
    EXPECT_TRUE(c.flags & velocity_command_t::FLAG_VALID);
    EXPECT_NEAR(std::hypot(c.velocity[0], c.velocity[1]), ilogmr::scene::kMaxHandSpeed, 1e-9);
    EXPECT_GT(c.velocity[0], 0.5);
  }
  {
    // On the right edge of the workspace the rightward component goes to zero.
    StateStream edge(lcm, 200.0, {ilogmr::scene::kWorkspaceMax[0], 0.7}, 1000000);
    edge.start();
    ASSERT_TRUE(out.wait(
        [&] {
          const auto& c = out.commands_locked();
          return !c.empty() && c.back().state_seq >= 1000000 + 5;
        },
        60s));
    edge.stop();
    const auto c = out.commands().back();
    EXPECT_TRUE(c.flags & velocity_command_t::FLAG_CLAMPED);
    EXPECT_LE(c.velocity[0], 0.0);
  }
  ASSERT_TRUE(
      out.wait([&] { return !out.statuses_locked().empty() && out.statuses_locked().back().clamped >= 20; }, 60s));
  ctl.stop();
  EXPECT_EQ(ctl.summary().clamped, ctl.summary().predictions) << "every command of these demonstrations was clamped";
}

TEST(ControllerLoop, TwoThousandTicksWithoutAHeapAllocation) {
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  ControllerConfig cfg = config();
  cfg.rate_hz = 1000.0;
  cfg.model.num_neighbors = 200;
  cfg.model.num_components = 2;
  Controller ctl(cfg, ctltest::reach_demos(20, 100));
  const auto before = ilogmr::controller::alloc::tick_allocations();
  ctl.start(lcm, true);
  StateStream states(lcm, 1000.0);
  states.start();
  // Learning and forgetting during the run exercise the model swap too.
  std::this_thread::sleep_for(300ms);
  send_event(lcm, demo_event_t::DELETED, 3);
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (ctl.summary().predictions < 2000 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
  }
  states.stop();
  ctl.stop();
  const auto s = ctl.summary();
  std::printf("%s\n", s.to_string().c_str());
  EXPECT_GE(s.predictions, 2000);
  EXPECT_EQ(s.learner.swaps, 1);
  EXPECT_EQ(ilogmr::controller::alloc::tick_allocations() - before, 0);
  EXPECT_EQ(s.tick_allocations - before, 0);
  EXPECT_EQ(out.last_status().tick_allocations - before, 0) << "reported in the status too";
}

TEST(ControllerLoop, TheAllocationGuardFiresInTheTick) {
  lcm::LCM lcm("memq://");
  ControllerConfig cfg = config();
  cfg.debug_allocate_in_tick = true;
  Controller ctl(cfg, ctltest::reach_demos(4, 60));
  const auto before = ilogmr::controller::alloc::tick_allocations();
  ctl.start(lcm, true);
  StateStream states(lcm, 200.0);
  states.start();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (ctl.summary().ticks < 20 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  states.stop();
  ctl.stop();
  const auto s = ctl.summary();
  EXPECT_GE(s.ticks, 20);
  EXPECT_GE(s.tick_allocations - before, s.ticks) << "one counted allocation per tick";
}

}  // namespace
