// The ilogmr-controller binary as a separate process: --help, bad flags, signal shutdown with the
// final zero command, teach mode, missing and corrupt stores, the allocation guard.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "controller_process_util.hpp"
#include "ilogmr/controller_status_t.hpp"

namespace {

using ctltest::Figures;
using ctltest::parse_figures;
using ctltest::Process;
using ctltest::read_file;
using ctltest::read_log;
using ctltest::write_state_log;
using ctltest::write_store;
using ilogmr::velocity_command_t;
using namespace std::chrono_literals;

TEST(ControllerDaemon, HelpAndBadFlags) {
  ctltest::TempDir dir;
  {
    Process p({"--help"}, dir.file("help.txt"));
    ASSERT_TRUE(p.started());
    EXPECT_EQ(p.wait(60s), 0);
    EXPECT_NE(p.output().find("--store"), std::string::npos);
    EXPECT_NE(p.output().find("--lockstep"), std::string::npos);
  }
  {
    Process p({"--rate", "0"}, dir.file("bad.txt"));
    const auto rc = p.wait(60s);
    ASSERT_TRUE(rc.has_value());
    EXPECT_EQ(*rc, 2);
    EXPECT_NE(p.output().find("rate_hz"), std::string::npos) << p.output();
  }
  {
    Process p({"--no-such-flag"}, dir.file("bad2.txt"));
    const auto rc = p.wait(60s);
    ASSERT_TRUE(rc.has_value());
    EXPECT_EQ(*rc, 2) << "one exit code for every usage error";
  }
}

TEST(ControllerDaemon, SigtermAndSigintPublishTheFinalZeroAndExitZero) {
  ctltest::TempDir dir;
  for (int sig : {SIGTERM, SIGINT}) {
    const std::string out = dir.file("out" + std::to_string(sig) + ".lcmlog");
    // memq:// gives no input (stale: zero commands every tick); the output goes to a log.
    Process p({"--url", "memq://", "--no-store", "--mode", "reproduce", "--output-url", "file://" + out + "?mode=w"},
              dir.file("log" + std::to_string(sig) + ".txt"));
    ASSERT_TRUE(p.wait_output("running", 60s)) << p.output();
    // Some ticks' commands in the log (the log is written as it goes), then the signal.
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (read_log<velocity_command_t>(out, ilogmr::channels::kCommand).size() < 5 &&
           std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(20ms);
    }
    p.signal(sig);
    const auto rc = p.wait(60s);
    ASSERT_TRUE(rc.has_value()) << "did not stop on signal " << sig;
    EXPECT_EQ(*rc, 0) << p.output();
    EXPECT_NE(p.output().find(sig == SIGTERM ? "SIGTERM" : "SIGINT"), std::string::npos);
    EXPECT_NE(p.output().find("LCM URL memq:// (not the default"), std::string::npos) << "the URL is printed";
    const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
    ASSERT_GE(commands.size(), 5u);
    for (std::size_t i = 0; i + 1 < commands.size(); ++i) {
      EXPECT_EQ(commands[i].flags, velocity_command_t::FLAG_STALE);
      EXPECT_EQ(commands[i].velocity[0], 0.0);
    }
    const auto& last = commands.back();
    EXPECT_EQ(last.flags, velocity_command_t::FLAG_SHUTDOWN);
    EXPECT_EQ(last.velocity[0], 0.0);
    EXPECT_EQ(last.velocity[1], 0.0);
    EXPECT_EQ(last.state_seq, -1);
    const auto statuses = read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus);
    ASSERT_FALSE(statuses.empty()) << "a status at 10 Hz";
    EXPECT_TRUE(statuses.back().stale);
    EXPECT_EQ(statuses.back().tick_allocations, 0);
  }
}

TEST(ControllerDaemon, TeachModeStopsWithoutACommand) {
  ctltest::TempDir dir;
  const std::string out = dir.file("out.lcmlog");
  Process p({"--url", "memq://", "--no-store", "--mode", "teach", "--output-url", "file://" + out + "?mode=w"},
            dir.file("log.txt"));
  ASSERT_TRUE(p.wait_output("running", 60s)) << p.output();
  std::this_thread::sleep_for(300ms);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(60s), 0);
  EXPECT_TRUE(read_log<velocity_command_t>(out, ilogmr::channels::kCommand).empty())
      << "teach mode never commands, not even at shutdown";
  EXPECT_FALSE(read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus).empty());
}

TEST(ControllerDaemon, RealTimeSetupWarnsAndContinuesWhenNotPermitted) {
  if (geteuid() != 0 || access("/usr/bin/setpriv", X_OK) != 0) GTEST_SKIP() << "needs root and setpriv";
  ctltest::TempDir dir;
  // As an unprivileged user: SCHED_FIFO is refused, mlockall is not attempted under a small limit.
  Process p("/usr/bin/setpriv",
            {"--reuid=65534", "--regid=65534", "--clear-groups", ctltest::kBinary, "--url", "memq://", "--no-store",
             "--mode", "reproduce", "--mlockall", "--sched-fifo", "10"},
            dir.file("log.txt"));
  ASSERT_TRUE(p.wait_output("running", 60s)) << p.output();
  std::this_thread::sleep_for(200ms);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(60s), 0) << p.output();
  const std::string out = p.output();
  EXPECT_NE(out.find("warning: SCHED_FIFO failed"), std::string::npos) << out;
  EXPECT_NE(out.find("warning: mlockall"), std::string::npos) << out;
  EXPECT_NE(out.find("final zero command"), std::string::npos) << out;
}

TEST(ControllerDaemon, MissingStoreIsAnErrorUnlessAllowedEmpty) {
  ctltest::TempDir dir;
  const std::string store = dir.file("none.db");
  {
    Process refused({"--url", "memq://", "--store", store}, dir.file("refused.txt"));
    const auto rc = refused.wait(60s);
    ASSERT_TRUE(rc.has_value()) << "a missing store must not start the controller";
    EXPECT_EQ(*rc, 3);
    EXPECT_NE(refused.output().find(store + ": no such store"), std::string::npos) << refused.output();
  }
  Process p({"--url", "memq://", "--store", store, "--allow-empty-store"}, dir.file("log.txt"));
  ASSERT_TRUE(p.wait_output("running", 60s)) << p.output();
  EXPECT_NE(p.output().find("note: no demonstration store at " + store), std::string::npos) << p.output();
  EXPECT_FALSE(std::filesystem::exists(store)) << "read-only: the controller never creates a store";
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(60s), 0);
}

TEST(ControllerDaemon, CorruptStoresAreRefusedNamingTheFile) {
  ctltest::TempDir dir;
  // Not a database at all.
  const std::string garbage = dir.file("garbage.db");
  {
    std::ofstream f(garbage, std::ios::binary);
    for (int i = 0; i < 10000; ++i) f.put(static_cast<char>(i * 31 + 7));
  }
  // A store whose samples were altered on disk: the checksum must catch it.
  const std::string altered = dir.file("altered.db");
  write_store(altered, 4, 100);
  {
    const std::string bytes = read_file(altered);
    std::fstream f(altered, std::ios::in | std::ios::out | std::ios::binary);
    // The first sample's velocity, as stored (little-endian float64), found and altered.
    const auto demo = ctltest::reach_demos(4, 100, 99)[1];
    const double v = demo.samples[10].velocity[0];
    char pattern[8];
    std::memcpy(pattern, &v, 8);
    const auto at = bytes.find(std::string(pattern, 8));
    ASSERT_NE(at, std::string::npos) << "sample bytes found in the store file";
    const double w = v + 0.25;
    f.seekp(static_cast<std::streamoff>(at));
    f.write(reinterpret_cast<const char*>(&w), 8);
  }
  // A store cut in half.
  const std::string truncated = dir.file("truncated.db");
  write_store(truncated, 20, 300);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(truncated) / 2);

  for (const auto& store : {garbage, altered, truncated}) {
    Process p({"--url", "memq://", "--store", store}, store + ".txt");
    const auto rc = p.wait(20s);
    ASSERT_TRUE(rc.has_value()) << store << ": the controller must not run";
    EXPECT_EQ(*rc, 3) << p.output();
    EXPECT_NE(p.output().find("error"), std::string::npos) << p.output();
    EXPECT_NE(p.output().find(store), std::string::npos) << "names the file: " << p.output();
    EXPECT_EQ(p.output().find("running"), std::string::npos) << p.output();
    std::printf("%s\n", p.output().substr(p.output().find("error")).c_str());
  }
}

TEST(ControllerDaemon, TheAllocationGuardFiresInTheDaemon) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 4, 100);
  const std::string states = dir.file("states.lcmlog");
  write_state_log(states, 300, 10000);
  Process p(
      {"--url", "file://" + states + "?speed=0", "--lockstep", "--watchdog-ms", "10000", "--mode", "reproduce",
       "--store", store, "--output-url", "file://" + dir.file("out.lcmlog") + "?mode=w", "--debug-allocate-in-tick"},
      dir.file("log.txt"));
  const auto rc = p.wait(60s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << p.output();
  const Figures f = parse_figures(p.output());
  EXPECT_EQ(f.ticks, 300);
  EXPECT_GE(f.allocations, 300) << "one counted allocation per tick: " << p.output();
}

}  // namespace
