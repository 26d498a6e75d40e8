// Tests of the experiment's child-process handling (tools/runner/process.cpp).
#include "process.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

using ilogmr::runner::Process;
using namespace std::chrono_literals;

namespace {
std::string temp_log(const char* tag) {
  return "/tmp/ilogmr_process_test_" + std::to_string(getpid()) + "_" + tag + ".log";
}
}  // namespace

TEST(Process, ExitCodeAndLog) {
  const std::string log = temp_log("exit");
  std::remove(log.c_str());
  Process p("sh", {"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, log);
  const auto rc = p.wait_for(5s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 3);
  EXPECT_FALSE(p.running());
  const std::string tail = p.log_tail();
  EXPECT_NE(tail.find("out"), std::string::npos);
  EXPECT_NE(tail.find("err"), std::string::npos);
  std::remove(log.c_str());
}

TEST(Process, TimeoutThenStop) {
  const std::string log = temp_log("stop");
  Process p("sleep", {"/bin/sleep", "100"}, log);
  EXPECT_TRUE(p.running());
  EXPECT_FALSE(p.wait_for(50ms).has_value());
  // stop() returns when the child has exited, not after the grace period (a long one here).
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(p.stop(60s), 128 + SIGTERM);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 60s);
  EXPECT_FALSE(p.running());
  std::remove(log.c_str());
}

TEST(Process, StubbornChildIsKilled) {
  const std::string log = temp_log("kill");
  Process p("sh", {"/bin/sh", "-c", "trap '' TERM; echo trapped; while :; do sleep 0.05; done"}, log);
  const auto deadline = std::chrono::steady_clock::now() + 60s;  // the shell has installed its trap
  while (p.log_tail().find("trapped") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_NE(p.log_tail().find("trapped"), std::string::npos);
  EXPECT_EQ(p.stop(200ms), 128 + SIGKILL);
  std::remove(log.c_str());
}

TEST(Process, DestructorStopsChild) {
  const std::string log = temp_log("dtor");
  pid_t pid;
  {
    Process p("sleep", {"/bin/sleep", "100"}, log);
    pid = p.pid();
    EXPECT_EQ(kill(pid, 0), 0);
  }
  EXPECT_NE(kill(pid, 0), 0);  // reaped: no such process
  std::remove(log.c_str());
}

TEST(Process, MissingProgramThrows) {
  EXPECT_THROW(Process("nope", {"/nonexistent/ilogmr-nope"}, temp_log("missing")), std::runtime_error);
  EXPECT_THROW(Process("empty", {}, temp_log("empty")), std::runtime_error);
}
