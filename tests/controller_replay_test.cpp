// Replay: a lockstep reproduction (controller + simulator in-process over memq://) is recorded
// into an LCM log; the log is replayed twice into fresh controllers through file://LOG?speed=0,
// each publishing into its own file:// log. Both replays must give the same command bytes, and
// the same commands as the recorded run. A log of two episodes with the same states gives the
// same commands in both (the per-framing state is forgotten at each new episode).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "controller/control_loop.hpp"
#include "controller_test_util.hpp"
#include "sim/sim_node.hpp"

namespace {

using ilogmr::velocity_command_t;
using ilogmr::controller::Controller;
using ilogmr::controller::ControllerConfig;
using ilogmr::controller::Demo;
using namespace std::chrono_literals;

using Bytes = std::vector<std::uint8_t>;

// Writes every message on an LCM instance into a log file (as lcm-logger does).
class Recorder {
 public:
  Recorder(lcm::LCM& lcm, const std::string& path) : lcm_(lcm), log_(path, "w") {
    sub_ = lcm.subscribe(".*", &Recorder::on_message, this);
  }
  ~Recorder() { lcm_.unsubscribe(sub_); }
  bool good() const { return log_.good(); }
  std::int64_t events() {
    std::lock_guard<std::mutex> lock(mu_);
    return events_;
  }

 private:
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    std::lock_guard<std::mutex> lock(mu_);
    lcm::LogEvent e;
    e.eventnum = events_++;
    e.timestamp = rbuf->recv_utime;
    e.channel = channel;
    e.datalen = static_cast<std::int32_t>(rbuf->data_size);
    e.data = rbuf->data;
    log_.writeEvent(&e);
  }

  lcm::LCM& lcm_;
  lcm::LogFile log_;
  lcm::Subscription* sub_ = nullptr;
  std::mutex mu_;
  std::int64_t events_ = 0;
};

// The payloads of every event on `channel` in a log.
std::vector<Bytes> read_channel(const std::string& path, const std::string& channel) {
  std::vector<Bytes> out;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    out.emplace_back(p, p + e->datalen);
  }
  return out;
}

velocity_command_t decode(const Bytes& b) {
  velocity_command_t c{};
  EXPECT_TRUE(ilogmr::decode_exact(b.data(), static_cast<std::int64_t>(b.size()), c));
  return c;
}

std::vector<Demo> demos() {
  const auto object = ilogmr::scene::region_center(ilogmr::scene::Region::kLowerLeft);
  std::vector<Demo> d;
  for (int i = 0; i < 10; ++i) {
    const double a = 0.015 * (i - 5);
    d.push_back(ctltest::reach_demo(i + 1, {ilogmr::scene::kCenter[0] + a, ilogmr::scene::kCenter[1] - a},
                                    {object[0] + a, object[1]}, 200));
  }
  return d;
}

ControllerConfig lockstep_config() {
  ControllerConfig c;
  c.lockstep = true;
  c.watchdog_ms = 10000;  // no watchdog tick may interleave on a loaded machine
  c.initial_mode = ilogmr::controller_mode_t::REPRODUCE;
  c.model.num_neighbors = 100;
  return c;
}

std::vector<Bytes> replay(const std::string& input, const std::string& output) {
  ControllerConfig c = lockstep_config();
  c.url = "file://" + input + "?speed=0";
  c.output_url = "file://" + output + "?mode=w";
  Controller ctl(c, demos());
  ctl.start();
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (!ctl.finished() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_TRUE(ctl.finished()) << "the replay reached the end of the log";
  ctl.stop();
  std::printf("replay: %s\n", ctl.summary().to_string().c_str());
  return read_channel(output, ilogmr::channels::kCommand);
}

TEST(ControllerReplay, ReplaysGiveTheRecordedCommandsBitForBit) {
  ctltest::TempDir dir;
  const std::string recording = dir.file("reproduction.lcmlog");
  constexpr int kSteps = 250;
  {
    lcm::LCM lcm("memq://");
    Recorder recorder(lcm, recording);
    ASSERT_TRUE(recorder.good());
    ilogmr::sim::SimNodeOptions so;
    so.lockstep = true;
    so.lockstep_timeout_ms = 5000;
    so.max_steps = kSteps;
    so.object = ilogmr::scene::region_center(ilogmr::scene::Region::kLowerLeft);
    so.start = ilogmr::scene::kCenter;
    so.quiet = true;
    ilogmr::sim::SimNode sim(lcm, so);
    ControllerConfig c = lockstep_config();
    c.url = "memq://";
    Controller ctl(c, demos());
    ctl.start(lcm, false);
    std::atomic<bool> stop{false};
    const auto counters = sim.run(stop);
    ctl.stop();
    EXPECT_EQ(counters.lockstep_timeouts, 0);
    ASSERT_GE(recorder.events(), 2 * kSteps) << "states and commands were recorded";
  }
  const auto recorded = read_channel(recording, ilogmr::channels::kCommand);
  const auto states = read_channel(recording, ilogmr::channels::kState);
  ASSERT_GE(states.size(), static_cast<std::size_t>(kSteps));
  ASSERT_GE(recorded.size(), static_cast<std::size_t>(kSteps));

  const auto first = replay(recording, dir.file("replay1.lcmlog"));
  const auto second = replay(recording, dir.file("replay2.lcmlog"));

  // Two replays: identical bytes, message for message (the final shutdown command included).
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) ASSERT_EQ(first[i], second[i]) << "command " << i;
  // One answer per logged state, then the final zero.
  ASSERT_EQ(first.size(), states.size() + 1);
  EXPECT_EQ(decode(first.back()).flags, velocity_command_t::FLAG_SHUTDOWN);

  // The replay answers each state exactly as the recorded run did.
  std::size_t compared = 0;
  for (std::size_t i = 0; i < recorded.size() && i < first.size(); ++i) {
    const auto r = decode(recorded[i]);
    if (r.state_seq < 0) continue;
    ASSERT_EQ(recorded[i], first[static_cast<std::size_t>(r.state_seq)]) << "state " << r.state_seq;
    EXPECT_TRUE(r.flags & velocity_command_t::FLAG_VALID);
    ++compared;
  }
  EXPECT_GE(compared, static_cast<std::size_t>(kSteps));
  std::printf("%zu states, %zu recorded commands compared, replays identical (%zu commands)\n", states.size(), compared,
              first.size());
}

TEST(ControllerReplay, ANewEpisodeStartsFromAFreshModelState) {
  // Two episodes with the same states: the controller forgets the per-framing state (warm-start
  // mixtures, E_f memory) at the episode change, so the second episode's commands repeat the
  // first's bit for bit. Carried over, they would differ from its first tick on.
  ctltest::TempDir dir;
  const std::string states_log = dir.file("two_episodes.lcmlog");
  constexpr int kSteps = 40;
  {
    lcm::LogFile log(states_log, "w");
    ASSERT_TRUE(log.good());
    std::int64_t seq = 0;
    for (int episode = 1; episode <= 2; ++episode) {
      std::array<double, 2> hand = ilogmr::scene::kCenter;
      for (int k = 0; k < kSteps; ++k, ++seq) {
        ilogmr::arm_state_t st = ctltest::make_state(seq, hand, ilogmr::scene::kCenter,
                                                     ilogmr::scene::region_center(ilogmr::scene::Region::kLowerLeft));
        st.episode_id = episode;
        ctltest::write_state(log, st, seq);
        hand[0] -= 0.004;  // towards the lower-left object
        hand[1] -= 0.004;
      }
    }
  }
  const auto commands = replay(states_log, dir.file("commands.lcmlog"));
  std::vector<velocity_command_t> by_seq(2 * kSteps);
  std::vector<bool> seen(2 * kSteps, false);
  for (const auto& b : commands) {
    const auto c = decode(b);
    if (c.state_seq < 0 || c.state_seq >= 2 * kSteps) continue;
    ASSERT_TRUE(c.flags & velocity_command_t::FLAG_VALID) << c.state_seq;
    by_seq[static_cast<std::size_t>(c.state_seq)] = c;
    seen[static_cast<std::size_t>(c.state_seq)] = true;
  }
  int differs_within_episode = 0;
  for (std::size_t k = 0; k < kSteps; ++k) {
    ASSERT_TRUE(seen[k] && seen[k + kSteps]) << "a command for states " << k << " and " << k + kSteps;
    const auto& a = by_seq[k];
    const auto& b = by_seq[k + kSteps];
    EXPECT_EQ(std::memcmp(a.velocity, b.velocity, sizeof(a.velocity)), 0) << "step " << k;
    EXPECT_EQ(std::memcmp(a.covariance, b.covariance, sizeof(a.covariance)), 0) << "step " << k;
    if (k > 0) differs_within_episode += a.velocity[0] != by_seq[k - 1].velocity[0];
  }
  EXPECT_GT(differs_within_episode, kSteps / 2) << "the states move, so do the commands";
}

TEST(ControllerReplay, PausesLongerThanTheWatchdogKeepTheModelsMemory) {
  // Lockstep: the answer to a state depends on the stream only. The same states, once replayed as
  // fast as they go and once published one by one with the watchdog (5 ms) firing between some of
  // them, get bit-identical answers: a watchdog tick in lockstep publishes a stale zero but leaves
  // the warm start and the E_f memory alone (reset, they would differ from the next state on).
  ctltest::TempDir dir;
  const std::string states_log = dir.file("states.lcmlog");
  constexpr int kSteps = 40;
  std::vector<ilogmr::arm_state_t> states;
  {
    lcm::LogFile log(states_log, "w");
    ASSERT_TRUE(log.good());
    std::array<double, 2> hand = ilogmr::scene::kCenter;
    for (int k = 0; k < kSteps; ++k) {
      states.push_back(ctltest::make_state(k, hand, ilogmr::scene::kCenter,
                                           ilogmr::scene::region_center(ilogmr::scene::Region::kLowerLeft)));
      ctltest::write_state(log, states.back(), k);
      hand[0] -= 0.004;
      hand[1] -= 0.004;
    }
  }
  std::vector<velocity_command_t> reference(kSteps);
  for (const auto& b : replay(states_log, dir.file("reference.lcmlog"))) {
    const auto c = decode(b);
    if (c.state_seq >= 0 && c.state_seq < kSteps) reference[static_cast<std::size_t>(c.state_seq)] = c;
  }

  ControllerConfig c = lockstep_config();
  c.url = "memq://";
  c.watchdog_ms = 5;
  lcm::LCM lcm("memq://");
  ctltest::Collector out(lcm);
  Controller ctl(c, demos());
  ctl.start(lcm, true);
  auto answered = [&](std::int64_t seq) {
    for (const auto& cmd : out.commands_locked()) {
      if (cmd.state_seq == seq) return true;
    }
    return false;
  };
  auto stale_commands = [](const std::vector<velocity_command_t>& cmds) {
    std::size_t n = 0;
    for (const auto& cmd : cmds) n += (cmd.flags & velocity_command_t::FLAG_STALE) != 0;
    return n;
  };
  int pauses = 0;
  for (int k = 0; k < kSteps; ++k) {
    ctltest::publish(lcm, ilogmr::channels::kState, states[static_cast<std::size_t>(k)]);
    ASSERT_TRUE(out.wait([&] { return answered(k); }, 60s)) << "no answer to state " << k;
    if (k % 5 == 2) {  // a pause: wait until the watchdog has fired (a condition, not a time)
      const std::size_t before = stale_commands(out.commands());
      ASSERT_TRUE(out.wait([&] { return stale_commands(out.commands_locked()) > before; }, 60s))
          << "the watchdog did not fire";
      ++pauses;
    }
  }
  ctl.stop();
  EXPECT_GT(ctl.summary().stale_ticks, 0);
  std::vector<bool> seen(kSteps, false);
  for (const auto& cmd : out.commands()) {
    if (cmd.state_seq < 0 || cmd.state_seq >= kSteps) continue;
    const auto& r = reference[static_cast<std::size_t>(cmd.state_seq)];
    ASSERT_TRUE(cmd.flags & velocity_command_t::FLAG_VALID) << cmd.state_seq;
    EXPECT_EQ(std::memcmp(cmd.velocity, r.velocity, sizeof(r.velocity)), 0) << "state " << cmd.state_seq;
    EXPECT_EQ(std::memcmp(cmd.covariance, r.covariance, sizeof(r.covariance)), 0) << "state " << cmd.state_seq;
    seen[static_cast<std::size_t>(cmd.state_seq)] = true;
  }
  for (int k = 0; k < kSteps; ++k) EXPECT_TRUE(seen[static_cast<std::size_t>(k)]) << "state " << k;
  std::printf("%d pauses with the watchdog firing; %d answers identical to the unpaused replay\n", pauses, kSteps);
}

}  // namespace
