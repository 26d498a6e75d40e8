// The ilogmr-controller binary as a separate process: --help, signal shutdown with the final zero
// command, store errors, and the tick budget and allocation count measured in the daemon at the
// paper's settings (N = 200, M = 2, three framings, 6000 stored samples, >= 2000 ticks).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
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

#include "controller_test_util.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "store/demo_store.hpp"

extern char** environ;

namespace {

using ilogmr::velocity_command_t;
using namespace std::chrono_literals;

const std::string kBinary = std::string(ILOGMR_BIN_DIR) + "/ilogmr-controller";

std::string read_file(const std::string& path) {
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
  Process(const std::vector<std::string>& args, const std::string& log) : log_(log) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(kBinary.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const int rc = posix_spawn(&pid_, kBinary.c_str(), &fa, nullptr, argv.data(), environ);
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
void write_state_log(const std::string& path, int n, std::int64_t dt_us) {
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
    const auto bytes = ctltest::encode(s);
    lcm::LogEvent e;
    e.eventnum = i;
    e.timestamp = s.utime;
    e.channel = ilogmr::channels::kState;
    e.datalen = static_cast<std::int32_t>(bytes.size());
    e.data = const_cast<std::uint8_t*>(bytes.data());
    log.writeEvent(&e);
  }
}

// A store with `demos` demonstrations of `samples` each.
void write_store(const std::string& path, int demos, int samples) {
  ilogmr::store::DemoStore st(path);
  for (const auto& d : ctltest::reach_demos(demos, samples, 99)) st.commit(d.samples, "controller_daemon_test");
}

struct Figures {
  double p50 = -1, p99 = -1, max = -1;
  long ticks = -1, allocations = -1;
};

Figures parse_figures(const std::string& out) {
  Figures f;
  std::smatch m;
  const std::regex compute(R"(tick compute \[us\]: p50 ([0-9.e+]+), p99 ([0-9.e+]+), max ([0-9.e+]+) over ([0-9]+) ticks)");
  if (std::regex_search(out, m, compute)) {
    f.p50 = std::stod(m[1]);
    f.p99 = std::stod(m[2]);
    f.max = std::stod(m[3]);
    f.ticks = std::stol(m[4]);
  }
  const std::regex alloc(R"(tick_allocations ([0-9]+))");
  if (std::regex_search(out, m, alloc)) f.allocations = std::stol(m[1]);
  return f;
}

TEST(ControllerDaemon, HelpAndBadFlags) {
  ctltest::TempDir dir;
  {
    Process p({"--help"}, dir.file("help.txt"));
    ASSERT_TRUE(p.started());
    EXPECT_EQ(p.wait(10s), 0);
    EXPECT_NE(p.output().find("--store"), std::string::npos);
    EXPECT_NE(p.output().find("--lockstep"), std::string::npos);
  }
  {
    Process p({"--rate", "0"}, dir.file("bad.txt"));
    const auto rc = p.wait(10s);
    ASSERT_TRUE(rc.has_value());
    EXPECT_EQ(*rc, 2);
    EXPECT_NE(p.output().find("rate_hz"), std::string::npos) << p.output();
  }
  {
    Process p({"--no-such-flag"}, dir.file("bad2.txt"));
    const auto rc = p.wait(10s);
    ASSERT_TRUE(rc.has_value());
    EXPECT_NE(*rc, 0);
  }
}

TEST(ControllerDaemon, SigtermAndSigintPublishTheFinalZeroAndExitZero) {
  ctltest::TempDir dir;
  for (int sig : {SIGTERM, SIGINT}) {
    const std::string out = dir.file("out" + std::to_string(sig) + ".lcmlog");
    // memq:// gives no input (stale: zero commands every tick); the output goes to a log.
    Process p({"--url", "memq://", "--no-store", "--mode", "reproduce", "--output-url", "file://" + out + "?mode=w"},
              dir.file("log" + std::to_string(sig) + ".txt"));
    ASSERT_TRUE(p.wait_output("running", 10s)) << p.output();
    std::this_thread::sleep_for(300ms);
    p.signal(sig);
    const auto rc = p.wait(10s);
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
  ASSERT_TRUE(p.wait_output("running", 10s)) << p.output();
  std::this_thread::sleep_for(300ms);
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(10s), 0);
  EXPECT_TRUE(read_log<velocity_command_t>(out, ilogmr::channels::kCommand).empty())
      << "teach mode never commands, not even at shutdown";
  EXPECT_FALSE(read_log<ilogmr::controller_status_t>(out, ilogmr::channels::kStatus).empty());
}

TEST(ControllerDaemon, MissingStoreStartsEmptyWithANote) {
  ctltest::TempDir dir;
  const std::string store = dir.file("none.db");
  Process p({"--url", "memq://", "--store", store}, dir.file("log.txt"));
  ASSERT_TRUE(p.wait_output("running", 10s)) << p.output();
  EXPECT_NE(p.output().find("note: no demonstration store at " + store), std::string::npos) << p.output();
  EXPECT_FALSE(std::filesystem::exists(store)) << "read-only: the controller never creates a store";
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(10s), 0);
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

TEST(ControllerDaemon, TickBudgetAndZeroAllocationsAtThePapersSettings) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);  // 6000 samples
  const std::string states = dir.file("states.lcmlog");
  constexpr int kStates = 2200;
  write_state_log(states, kStates, 10000);
  const std::string out = dir.file("commands.lcmlog");

  // Lockstep through the log as fast as the daemon goes: every state gets a tick.
  Process p({"--url", "file://" + states + "?speed=0", "--lockstep", "--watchdog-ms", "10000", "--mode",
             "reproduce", "--store", store, "--neighbors", "200", "--components", "2", "--framings", "paper",
             "--output-url", "file://" + out + "?mode=w"},
            dir.file("log.txt"));
  const auto rc = p.wait(120s);
  ASSERT_TRUE(rc.has_value()) << "the daemon stops at the end of the log";
  EXPECT_EQ(*rc, 0) << p.output();
  const std::string text = p.output();
  EXPECT_NE(text.find("model holds 6000 samples of 20 demonstrations"), std::string::npos) << text;
  const Figures f = parse_figures(text);
  std::printf("daemon, lockstep replay, N=200 M=2, 3 framings, 6000 samples: %ld ticks, tick compute p50 %.0f us, "
              "p99 %.0f us, max %.0f us; tick_allocations %ld\n",
              f.ticks, f.p50, f.p99, f.max, f.allocations);
  EXPECT_GE(f.ticks, 2000);
  EXPECT_EQ(f.allocations, 0);
  EXPECT_GT(f.p99, 0.0);
  EXPECT_LE(f.p99, 5000.0) << "generous bound (the target is 1 ms); the figures above are the real ones";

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
  for (const auto& s : statuses) EXPECT_EQ(s.tick_allocations, 0);
  EXPECT_EQ(statuses.back().store_size, 6000);
  EXPECT_EQ(statuses.back().demos, 20);
  EXPECT_EQ(statuses.back().num_framings, 3);
}

TEST(ControllerDaemon, FixedRateAgainstARealTimeStateStream) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 20, 300);
  const std::string states = dir.file("states.lcmlog");
  // 2 ms apart, replayed at recorded speed: a 500 Hz stream for 4.6 s.
  write_state_log(states, 2300, 2000);
  const std::string out = dir.file("commands.lcmlog");
  Process p({"--url", "file://" + states + "?speed=1", "--rate", "500", "--mode", "reproduce", "--store", store,
             "--output-url", "file://" + out + "?mode=w"},
            dir.file("log.txt"));
  const auto rc = p.wait(120s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << p.output();
  const Figures f = parse_figures(p.output());
  std::printf("daemon, 500 Hz fixed rate against a 500 Hz stream, 6000 samples: %ld ticks, p50 %.0f us, p99 %.0f us, "
              "max %.0f us; tick_allocations %ld\n",
              f.ticks, f.p50, f.p99, f.max, f.allocations);
  std::printf("%s\n", p.output().substr(p.output().find("ticks ")).c_str());
  EXPECT_GE(f.ticks, 2000);
  EXPECT_EQ(f.allocations, 0);
  EXPECT_LE(f.p99, 5000.0);
  const auto commands = read_log<velocity_command_t>(out, ilogmr::channels::kCommand);
  std::size_t valid = 0;
  for (const auto& c : commands) valid += (c.flags & velocity_command_t::FLAG_VALID) ? 1 : 0;
  EXPECT_GT(valid, 1500u);
}

TEST(ControllerDaemon, TheAllocationGuardFiresInTheDaemon) {
  ctltest::TempDir dir;
  const std::string store = dir.file("demos.db");
  write_store(store, 4, 100);
  const std::string states = dir.file("states.lcmlog");
  write_state_log(states, 300, 10000);
  Process p({"--url", "file://" + states + "?speed=0", "--lockstep", "--watchdog-ms", "10000", "--mode", "reproduce",
             "--store", store, "--output-url", "file://" + dir.file("out.lcmlog") + "?mode=w",
             "--debug-allocate-in-tick"},
            dir.file("log.txt"));
  const auto rc = p.wait(60s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 0) << p.output();
  const Figures f = parse_figures(p.output());
  EXPECT_EQ(f.ticks, 300);
  EXPECT_GE(f.allocations, 300) << "one counted allocation per tick: " << p.output();
}

}  // namespace
