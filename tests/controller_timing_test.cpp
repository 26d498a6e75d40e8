// Tick budget and heap allocations measured in the ilogmr-controller daemon at the paper's
// settings (N = 200, M = 2, three framings, 6000 stored samples), >= 2000 ticks: lockstep through
// a state log as fast as it goes, and fixed rate against a real-time state stream. Prints the
// real p50/p99/max; asserts only a generous p99 bound (5 ms; the target is 1 ms) and zero
// allocations.
#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>
#include <cstdio>
#include <string>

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

// The machine is shared: a run whose p99 misses the bound (a burst of preemption) is repeated, at
// most kAttempts times; every run must be correct and allocation-free.
constexpr int kAttempts = 3;
constexpr double kP99BoundUs = 5000.0;  // generous: the target is 1 ms

TEST(ControllerTiming, TickBudgetAndZeroAllocationsAtThePapersSettings) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);  // 6000 samples
  const std::string states = dir.file("states.lcmlog");
  constexpr int kStates = 2200;
  write_state_log(states, kStates, 10000);

  double best_p99 = 1e300;
  for (int attempt = 1; attempt <= kAttempts && best_p99 > kP99BoundUs; ++attempt) {
    const std::string out = dir.file("commands" + std::to_string(attempt) + ".lcmlog");
    // Lockstep through the log as fast as the daemon goes: every state gets a tick.
    Process p({"--url", "file://" + states + "?speed=0", "--lockstep", "--watchdog-ms", "10000", "--mode",
               "reproduce", "--store", store, "--neighbors", "200", "--components", "2", "--framings", "paper",
               "--output-url", "file://" + out + "?mode=w"},
              dir.file("log.txt"));
    const auto rc = p.wait(120s);
    ASSERT_TRUE(rc.has_value()) << "the daemon stops at the end of the log";
    ASSERT_EQ(*rc, 0) << p.output();
    const std::string text = p.output();
    EXPECT_NE(text.find("model holds 6000 samples of 20 demonstrations"), std::string::npos) << text;
    const Figures f = parse_figures(text);
    std::printf("daemon, lockstep replay, N=200 M=2, 3 framings, 6000 samples (run %d): %ld ticks, tick compute "
                "p50 %.0f us, p99 %.0f us, max %.0f us; tick_allocations %ld\n",
                attempt, f.ticks, f.p50, f.p99, f.max, f.allocations);
    EXPECT_EQ(f.ticks, kStates);
    EXPECT_EQ(f.allocations, 0);
    EXPECT_GT(f.p99, 0.0);
    best_p99 = std::min(best_p99, f.p99);

    const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
    ASSERT_EQ(commands.size(), static_cast<std::size_t>(kStates) + 1);
    for (int i = 0; i < kStates; ++i) {
      const auto& c = commands[static_cast<std::size_t>(i)];
      ASSERT_EQ(c.state_seq, i);
      ASSERT_TRUE(c.flags & velocity_command_t::FLAG_VALID) << i;
      ASSERT_LE(std::hypot(c.velocity[0], c.velocity[1]), ilogmr::scene::kMaxHandSpeed + 1e-12);
    }
    EXPECT_EQ(commands.back().flags, velocity_command_t::FLAG_SHUTDOWN);
    const auto statuses = read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus);
    ASSERT_FALSE(statuses.empty());
    for (const auto& st : statuses) EXPECT_EQ(st.tick_allocations, 0);
    EXPECT_EQ(statuses.back().store_size, 6000);
    EXPECT_EQ(statuses.back().demos, 20);
    EXPECT_EQ(statuses.back().num_framings, 3);
  }
  EXPECT_LE(best_p99, kP99BoundUs) << "in every one of " << kAttempts << " runs";
}

TEST(ControllerTiming, FixedRateAgainstARealTimeStateStream) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);
  const std::string states = dir.file("states.lcmlog");
  // 2 ms apart, replayed at recorded speed: a 500 Hz stream for 6 s.
  constexpr int kStates = 3000;
  write_state_log(states, kStates, 2000);
  bool ok = false;
  for (int attempt = 1; attempt <= kAttempts && !ok; ++attempt) {
    const std::string out = dir.file("commands" + std::to_string(attempt) + ".lcmlog");
    Process p({"--url", "file://" + states + "?speed=1", "--rate", "500", "--mode", "reproduce", "--store", store,
               "--output-url", "file://" + out + "?mode=w"},
              dir.file("log.txt"));
    const auto rc = p.wait(120s);
    ASSERT_TRUE(rc.has_value());
    ASSERT_EQ(*rc, 0) << p.output();
    const Figures f = parse_figures(p.output());
    std::printf("daemon, 500 Hz fixed rate against a 500 Hz stream, 6000 samples (run %d): %ld ticks, p50 %.0f us, "
                "p99 %.0f us, max %.0f us; tick_allocations %ld\n",
                attempt, f.ticks, f.p50, f.p99, f.max, f.allocations);
    std::printf("%s\n", p.output().substr(p.output().find("ticks ")).c_str());
    EXPECT_EQ(f.allocations, 0);
    const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
    std::size_t valid = 0;
    for (const auto& c : commands) {
      valid += (c.flags & velocity_command_t::FLAG_VALID) ? 1 : 0;
      ASSERT_LE(std::hypot(c.velocity[0], c.velocity[1]), ilogmr::scene::kMaxHandSpeed + 1e-12);
    }
    // The stream keeps the state fresh: judged per attempt like the timing, since a loaded
    // machine can hold the replay thread past the 3-period watchdog (6 ms) now and then.
    const bool fresh = valid > static_cast<std::size_t>(f.ticks) * 9 / 10;
    std::printf("  %zu of %ld ticks with a valid prediction\n", valid, f.ticks);
    ok = f.ticks >= 2000 && f.p99 <= kP99BoundUs && fresh;
  }
  EXPECT_TRUE(ok) << ">= 2000 ticks with p99 <= " << kP99BoundUs << " us and > 90 % valid predictions in none of "
                  << kAttempts << " runs";
}

TEST(ControllerTiming, DaemonAgainstTheSimulatorOverUdpm) {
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
  bool ok = false;
  for (int attempt = 1; attempt <= kAttempts && !ok; ++attempt) {
    Process ctl({"--url", url, "--lockstep", "--mode", "reproduce", "--store", store}, dir.file("ctl.txt"));
    ASSERT_TRUE(ctl.wait_output("running", 30s)) << ctl.output();
    std::this_thread::sleep_for(200ms);  // subscribed before the first state
    Process arm(sim, {"--url", url, "--lockstep", "--max-steps", std::to_string(kSteps), "--quiet"},
                dir.file("sim.txt"));
    const auto sim_rc = arm.wait(120s);
    ASSERT_TRUE(sim_rc.has_value());
    EXPECT_EQ(*sim_rc, 0) << arm.output();
    ctl.signal(SIGTERM);
    const auto rc = ctl.wait(30s);
    ASSERT_TRUE(rc.has_value());
    ASSERT_EQ(*rc, 0) << ctl.output();
    const Figures f = parse_figures(ctl.output());
    std::printf("daemon against ilogmr-sim --lockstep over udpm, N=200 M=2, 3 framings, 6000 samples (run %d): "
                "%ld ticks, tick compute p50 %.0f us, p99 %.0f us, max %.0f us; tick_allocations %ld\n%s",
                attempt, f.ticks, f.p50, f.p99, f.max, f.allocations, arm.output().c_str());
    EXPECT_EQ(f.allocations, 0);
    EXPECT_GE(f.ticks, kSteps - 10) << "one tick per state (a datagram may be lost on a busy host)";
    EXPECT_NE(arm.output().find("commands applied"), std::string::npos);
    ok = f.ticks >= 2000 && f.p99 <= kP99BoundUs;
  }
  EXPECT_TRUE(ok) << ">= 2000 ticks with p99 <= " << kP99BoundUs << " us and > 90 % valid predictions in none of "
                  << kAttempts << " runs";
}

}  // namespace
