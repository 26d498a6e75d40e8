// Helpers of the controller's process tests: spawning ilogmr-controller, reading LCM logs,
// writing state logs and stores, parsing the daemon's exit report.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "controller_test_util.hpp"
#include "store/demo_store.hpp"

extern char** environ;

namespace ctltest {

using namespace std::chrono_literals;

inline const std::string kBinary = std::string(ILOGMR_BIN_DIR) + "/ilogmr-controller";

inline std::string read_file(const std::string& path) {
  std::string out;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    std::fclose(f);
  }
  return out;
}

// A child process with stdout and stderr in files.
class Process {
 public:
  //! Runs ilogmr-controller with args.
  Process(const std::vector<std::string>& args, const std::string& log) : Process(kBinary, args, log) {}
  //! Runs program with args.
  Process(const std::string& program, const std::vector<std::string>& args, const std::string& log) : log_(log) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const int rc = posix_spawn(&pid_, program.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) pid_ = -1;
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  void signal(int sig) { kill(pid_, sig); }
  //! Exit status (or 128 + signal), nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() > deadline) return std::nullopt;
      std::this_thread::sleep_for(10ms);
    }
  }
  std::string output() const { return read_file(log_); }
  //! Waits until the output contains `text`.
  bool wait_output(const std::string& text, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (output().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

template <class Msg>
std::vector<Msg> read_log(const std::string& path, const std::string& channel) {
  std::vector<Msg> out;
  lcm::LogFile log(path, "r");
  if (!log.good()) return out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    Msg m{};
    EXPECT_TRUE(ilogmr::decode_exact(e->data, e->datalen, m));
    out.push_back(m);
  }
  return out;
}

// An LCM log of n arm states, dt_us apart, in episodes of 250 states that follow the reach
// demonstrations' motion (start in the central square, object in a corner).
inline void write_state_log(const std::string& path, int n, std::int64_t dt_us) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good());
  const auto demos = ctltest::reach_demos(8, 250, 1234);
  for (int i = 0; i < n; ++i) {
    const auto& d = demos[static_cast<std::size_t>((i / 250) % 8)];
    const auto& x = d.samples[static_cast<std::size_t>(i % 250)].state;
    // Invert make_state: hand = x[2..3], start = hand - x[0..1], object = x[6..7].
    auto s = ctltest::make_state(i, {x[2], x[3]}, {x[2] - x[0], x[3] - x[1]}, {x[6], x[7]});
    s.episode_id = i / 250;
    s.utime = 1000000 + i * dt_us;
    ctltest::write_state(log, s, i);
  }
}

// A store with `demos` demonstrations of `samples` each.
inline void write_store(const std::string& path, int demos, int samples) {
  ilogmr::store::DemoStore st(path);
  for (const auto& d : ctltest::reach_demos(demos, samples, 99)) st.commit(d.samples, "controller_daemon_test");
}

struct Figures {
  double p50 = -1, p99 = -1, max = -1;
  long ticks = -1, allocations = -1;
};

inline Figures parse_figures(const std::string& out) {
  Figures f;
  const auto at = out.find("tick compute [us]: p50 ");
  if (at != std::string::npos) {
    std::sscanf(out.c_str() + at, "tick compute [us]: p50 %lf, p99 %lf, max %lf over %ld ticks", &f.p50, &f.p99, &f.max,
                &f.ticks);
  }
  const auto a = out.find("tick_allocations ");
  if (a != std::string::npos) std::sscanf(out.c_str() + a, "tick_allocations %ld", &f.allocations);
  return f;
}

}  // namespace ctltest
