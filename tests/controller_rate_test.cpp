// The ilogmr-controller daemon at the paper's settings (N = 200, M = 2, three framings, 6000
// stored samples) for >= 2000 ticks: lockstep through a state log as fast as it goes, fixed rate
// (500 Hz) against a real-time state stream, and lockstep against ilogmr-sim over udpm. Asserts
// only what holds on any machine, however slow or loaded: every state answered (lockstep), zero
// heap allocations in the tick, every deadline either ticked or counted as an overrun, commands
// within the limits, the final zero command, the status counts. The tick times are printed, not
// asserted: the figures belong to tools/bench-daemon.
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "controller_process_util.hpp"
#include "ilogmr/controller_status_t.hpp"

namespace {

using ctltest::Figures;
using ctltest::parse_figures;
using ctltest::Process;
using ctltest::read_log;
using ctltest::write_state_log;
using ctltest::write_store;
using ilogmr::velocity_command_t;
using namespace std::chrono_literals;

// A count from the daemon's exit report, e.g. summary_count(text, "overruns ") for
// "ticks 3000, overruns 12, ..."; -1 when absent.
long summary_count(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  long v = -1;
  if (at != std::string::npos) std::sscanf(text.c_str() + at + key.size(), "%ld", &v);
  return v;
}

void print_figures(const char* what, const Figures& f, long overruns) {
  std::printf(
      "%s: %ld ticks, %ld overruns, tick compute p50 %.0f us, p99 %.0f us, max %.0f us (printed, not "
      "asserted); tick_allocations %ld\n",
      what, f.ticks, overruns, f.p50, f.p99, f.max, f.allocations);
}

void expect_within_limits(const velocity_command_t& c) {
  ASSERT_TRUE(std::isfinite(c.velocity[0]) && std::isfinite(c.velocity[1]));
  ASSERT_LE(std::hypot(c.velocity[0], c.velocity[1]), ilogmr::scene::kMaxHandSpeed + 1e-12);
  if (!(c.flags & velocity_command_t::FLAG_VALID)) {
    EXPECT_EQ(c.velocity[0], 0.0) << "a command without a prediction is zero";
    EXPECT_EQ(c.velocity[1], 0.0);
  }
}

void expect_final_zero_command(const std::vector<velocity_command_t>& commands) {
  ASSERT_FALSE(commands.empty());
  EXPECT_EQ(commands.back().flags, velocity_command_t::FLAG_SHUTDOWN);
  EXPECT_EQ(commands.back().velocity[0], 0.0);
  EXPECT_EQ(commands.back().velocity[1], 0.0);
}

// Statuses: no tick allocation, the model's size, counters that never go back, overruns never
// more than the deadlines that passed.
void expect_statuses(const std::vector<ilogmr::controller_status_t>& statuses) {
  ASSERT_FALSE(statuses.empty());
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    const auto& st = statuses[i];
    EXPECT_EQ(st.tick_allocations, 0) << "status " << i;
    EXPECT_GE(st.overruns, 0);
    if (i > 0) {
      EXPECT_GE(st.ticks, statuses[i - 1].ticks) << "status " << i;
      EXPECT_GE(st.overruns, statuses[i - 1].overruns) << "status " << i;
      EXPECT_GE(st.commands, statuses[i - 1].commands) << "status " << i;
    }
  }
  EXPECT_EQ(statuses.back().store_size, 6000);
  EXPECT_EQ(statuses.back().demos, 20);
  EXPECT_EQ(statuses.back().num_framings, 3);
}

TEST(ControllerRate, LockstepAnswersEveryStateInOrderWithoutAllocating) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);  // 6000 samples
  const std::string states = dir.file("states.lcmlog");
  constexpr int kStates = 2200;
  write_state_log(states, kStates, 10000);
  const std::string out = dir.file("commands.lcmlog");
  // Lockstep through the log as fast as the daemon goes: every state gets a tick. The watchdog is
  // wide: in lockstep a state is fresh when its tick runs, and a descheduled daemon must not go
  // stale between two states of the log.
  Process p({"--url", "file://" + states + "?speed=0", "--lockstep", "--watchdog-ms", "10000", "--mode", "reproduce",
             "--store", store, "--num-neighbors", "200", "--num-components", "2", "--framings", "paper", "--output-url",
             "file://" + out + "?mode=w"},
            dir.file("log.txt"));
  const auto rc = p.wait(240s);
  ASSERT_TRUE(rc.has_value()) << "the daemon stops at the end of the log";
  ASSERT_EQ(*rc, 0) << p.output();
  const std::string text = p.output();
  EXPECT_NE(text.find("model holds 6000 samples of 20 demonstrations"), std::string::npos) << text;
  const Figures f = parse_figures(text);
  const long overruns = summary_count(text, "overruns ");
  print_figures("daemon, lockstep replay, N=200 M=2, 3 framings, 6000 samples", f, overruns);
  EXPECT_EQ(f.ticks, kStates) << text;
  EXPECT_EQ(summary_count(text, "ticks "), kStates) << text;
  EXPECT_EQ(overruns, 0) << "lockstep has no deadlines to miss";
  EXPECT_EQ(summary_count(text, "stale ticks "), 0) << text;
  EXPECT_EQ(f.allocations, 0);

  const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
  ASSERT_EQ(commands.size(), static_cast<std::size_t>(kStates) + 1) << "one command per state, then the final one";
  for (int i = 0; i < kStates; ++i) {
    const auto& c = commands[static_cast<std::size_t>(i)];
    ASSERT_EQ(c.state_seq, i) << "in order";
    ASSERT_TRUE(c.flags & velocity_command_t::FLAG_VALID) << i;
    expect_within_limits(c);
  }
  expect_final_zero_command(commands);
  const auto statuses = read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus);
  expect_statuses(statuses);
  EXPECT_EQ(statuses.back().overruns, 0);
}

TEST(ControllerRate, FixedRateCountsEveryDeadlineAsATickOrAnOverrun) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);
  const std::string states = dir.file("states.lcmlog");
  // 2 ms apart, replayed at recorded speed: a 500 Hz stream for 6 s.
  constexpr int kStates = 3000;
  constexpr double kRateHz = 500.0;
  write_state_log(states, kStates, 2000);
  const std::string out = dir.file("commands.lcmlog");
  const auto t0 = std::chrono::steady_clock::now();
  Process p({"--url", "file://" + states + "?speed=1", "--rate", "500", "--mode", "reproduce", "--store", store,
             "--output-url", "file://" + out + "?mode=w"},
            dir.file("log.txt"));
  const auto rc = p.wait(240s);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(rc.has_value());
  ASSERT_EQ(*rc, 0) << p.output();
  const std::string text = p.output();
  const Figures f = parse_figures(text);
  const long overruns = summary_count(text, "overruns ");
  print_figures("daemon, 500 Hz fixed rate against a 500 Hz stream, 6000 samples", f, overruns);
  std::printf("%s\n", text.substr(std::min(text.size(), text.find("ticks "))).c_str());
  EXPECT_EQ(f.allocations, 0);
  ASSERT_GT(f.ticks, 0);
  ASSERT_GE(overruns, 0);
  // The loop runs until the stream has ended (the replay paces its 3000 states over 5.998 s from
  // the opening of the log, a moment before the loop starts: 0.5 s allowed for that) and at most
  // as long as the process: every deadline of that span is a tick or an overrun.
  const long deadlines = f.ticks + overruns;
  const double stream_s = (kStates - 1) / kRateHz;
  EXPECT_GE(deadlines, static_cast<long>((stream_s - 0.5) * kRateHz))
      << "ticks " << f.ticks << " + overruns " << overruns;
  EXPECT_LE(deadlines, static_cast<long>(wall_s * kRateHz) + 1) << "in " << wall_s << " s of the process";

  const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
  // A command every tick (reproduce), then the final one: each published, or counted as dropped
  // when the I/O thread was held long enough to fill the queue.
  long published = -1, queued = -1, dropped = -1;
  const auto at = text.find("commands published ");
  ASSERT_NE(at, std::string::npos) << text;
  ASSERT_EQ(
      std::sscanf(text.c_str() + at, "commands published %ld (queued %ld, dropped %ld", &published, &queued, &dropped),
      3);
  std::printf("  commands published %ld, dropped %ld\n", published, dropped);
  ASSERT_EQ(static_cast<long>(commands.size()), published);
  EXPECT_EQ(queued, published);
  EXPECT_EQ(queued + dropped, f.ticks + 1);
  long valid = 0;
  std::int64_t last_seq = -1;
  for (std::size_t i = 0; i + 1 < commands.size(); ++i) {
    const auto& c = commands[i];
    expect_within_limits(c);
    if (c.flags & velocity_command_t::FLAG_VALID) {
      ++valid;
      ASSERT_GE(c.state_seq, 0);
      ASSERT_LT(c.state_seq, kStates);
    }
    if (c.state_seq >= 0) {
      ASSERT_GE(c.state_seq, last_seq) << "answers the newest state, never an older one";
      last_seq = c.state_seq;
    }
  }
  std::printf("  %ld of %ld ticks with a valid prediction (printed, not asserted beyond > 0)\n", valid, f.ticks);
  EXPECT_GT(valid, 0) << "the stream's states are predicted from";
  expect_final_zero_command(commands);
  const auto statuses = read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus);
  expect_statuses(statuses);
  EXPECT_LE(statuses.back().ticks, f.ticks);
  EXPECT_LE(statuses.back().overruns, overruns);
}

TEST(ControllerRate, LockstepAgainstTheSimulatorOverUdpm) {
  const std::string sim = std::string(ILOGMR_BIN_DIR) + "/ilogmr-sim";
  if (access(sim.c_str(), X_OK) != 0) GTEST_SKIP() << "no " << sim;
  if (std::system("ip route get 239.255.76.67 >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no multicast route (e.g. 'ip route add 224.0.0.0/4 dev lo')";
  }
  const std::string url = "udpm://239.255.76.67:7683?ttl=0";  // a port of its own
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);
  constexpr int kSteps = 2200;
  // The watchdog is wide: a descheduled simulator must not make the daemon go stale.
  Process ctl({"--url", url, "--lockstep", "--watchdog-ms", "10000", "--mode", "reproduce", "--store", store},
              dir.file("ctl.txt"));
  ASSERT_TRUE(ctl.wait_output("running", 60s)) << ctl.output();
  std::this_thread::sleep_for(200ms);  // a lost first state only costs one lockstep timeout
  // The simulator waits for each command up to 10 s, so a slow tick is answered, not timed out.
  Process arm(
      sim,
      {"--url", url, "--lockstep", "--lockstep-timeout-ms", "10000", "--max-steps", std::to_string(kSteps), "--quiet"},
      dir.file("sim.txt"));
  const auto sim_rc = arm.wait(600s);
  ASSERT_TRUE(sim_rc.has_value());
  EXPECT_EQ(*sim_rc, 0) << arm.output();
  ctl.signal(SIGTERM);
  const auto rc = ctl.wait(60s);
  ASSERT_TRUE(rc.has_value());
  ASSERT_EQ(*rc, 0) << ctl.output();
  const std::string text = ctl.output();
  const Figures f = parse_figures(text);
  const long overruns = summary_count(text, "overruns ");
  print_figures("daemon against ilogmr-sim --lockstep over udpm, N=500 M=2, 3 framings, 6000 samples", f, overruns);
  std::printf("%s\n", arm.output().c_str());
  EXPECT_EQ(f.allocations, 0);
  EXPECT_EQ(overruns, 0) << "lockstep has no deadlines to miss";
  // One tick per state; a datagram may be lost on a busy host (the simulator then steps with zero).
  const long states = summary_count(arm.output(), "published ");  // kSteps + 1: the last state is not stepped
  EXPECT_GE(f.ticks, kSteps - 10);
  EXPECT_LE(f.ticks, states) << arm.output();
  const long applied = summary_count(arm.output(), "commands applied ");
  EXPECT_GE(applied, kSteps - 10) << arm.output();
}

}  // namespace
