#include "pipeline.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/udpm_port.hpp"

namespace ilogmr::runner {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {
std::string fmt(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}
}  // namespace

// ---- Programs: the command lines of the four programs ----------------------------------------

std::vector<std::string> Programs::sim(const std::string& url) const {
  return {path("ilogmr-sim"), "--url", url, "--lockstep", "--rate-hz", fmt(rate_hz), "--progress-s", "0"};
}

std::vector<std::string> Programs::controller(const std::string& url, const std::string& store,
                                              const std::string& framings) const {
  // Status at 50 Hz (wall clock): framing weights every ~20 ms of the lockstep run.
  std::vector<std::string> a{path("ilogmr-controller"), "--url", url, "--lockstep", "--store", store,
                             "--status-rate",           "50"};
  if (!framings.empty()) {
    a.push_back("--framings");
    a.push_back(framings);
  }
  a.insert(a.end(), controller_extra.begin(), controller_extra.end());
  return a;
}

std::vector<std::string> Programs::recorder(const std::string& url, const std::string& store) const {
  return {path("ilogmr-recorder"), "--url", url, "--store", store, "record"};
}

std::vector<std::string> Programs::teacher(const std::string& url, const std::string& tasks, int demos_per_task,
                                           std::uint64_t seed, const std::string& csv) const {
  // The recorder is always running here (check_alive stops the run if it dies), so the teacher
  // waits for its confirmation rather than give a demonstration again after the default 10 s: on
  // two loaded cores (the sanitizer pass, concurrent tests) a confirmation can take longer, and
  // a demonstration given twice is stored twice.
  std::vector<std::string> a{path("ilogmr-teacher"), "--url", url, "--seed", std::to_string(seed),
                             "--recorder-timeout",   "120"};
  if (csv.empty()) {
    a.insert(a.end(), {"--tasks", tasks, "--demos-per-task", std::to_string(demos_per_task)});
    a.insert(a.end(), teacher_extra.begin(), teacher_extra.end());
  } else {
    a.insert(a.end(), {"--csv", csv});
  }
  return a;
}

void Programs::check(bool teaching) const {
  std::string missing;
  for (const char* p : {"ilogmr-sim", "ilogmr-controller", "ilogmr-recorder", "ilogmr-teacher"}) {
    if (!teaching && (std::string(p) == "ilogmr-recorder" || std::string(p) == "ilogmr-teacher")) continue;
    if (access(path(p).c_str(), X_OK) != 0) missing += std::string(missing.empty() ? "" : ", ") + path(p);
  }
  if (!missing.empty())
    throw std::runtime_error("missing programs: " + missing +
                             " (build them: cmake --build <build> or use tools/experiment)");
}

namespace {
std::string port_lock_path(int port) {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ilogmr-udpm-" + std::to_string(port) + ".lock";
}
}  // namespace

bool UdpmReservation::try_port(int port, std::string& problem) {
  const std::string lock = port_lock_path(port);
  const int fd = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot create the port lock " + lock + ": " + std::strerror(errno));
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {  // another pipeline holds this port
    close(fd);
    problem = "port " + std::to_string(port) + " is reserved by another pipeline (" + lock + ")";
    return false;
  }
  const std::string url = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
  problem = udpm_port_problem(url);
  if (!problem.empty()) {
    close(fd);
    return false;
  }
  lock_fd_ = fd;
  port_ = port;
  url_ = url;
  return true;
}

UdpmReservation::UdpmReservation() {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  std::mt19937 rng(rd() ^ (static_cast<unsigned>(getpid()) << 16) ^ counter.fetch_add(1) * 7919u);
  const auto [eph_lo, eph_hi] = ephemeral_port_range();
  const int lo = 20000, hi = 65535;        // above the usual fixed LCM ports (7667, the tests' 76xx-79xx)
  std::vector<std::pair<int, int>> spans;  // the pieces of [lo, hi] outside the ephemeral range
  if (eph_lo > lo) spans.emplace_back(lo, std::min(hi, eph_lo - 1));
  if (eph_hi < hi) spans.emplace_back(std::max(lo, eph_hi + 1), hi);
  if (spans.empty()) spans.emplace_back(lo, hi);  // the range covers it all: the bind check decides
  int total = 0;
  for (const auto& [a, b] : spans) total += b - a + 1;
  std::uniform_int_distribution<int> pick(0, total - 1);
  std::string problem;
  for (int attempt = 0; attempt < 200; ++attempt) {
    int k = pick(rng), port = 0;
    for (const auto& [a, b] : spans) {
      if (k <= b - a) {
        port = a + k;
        break;
      }
      k -= b - a + 1;
    }
    if (try_port(port, problem)) return;
  }
  throw std::runtime_error("no free udpm port found in 200 tries; last: " + problem);
}

UdpmReservation::UdpmReservation(const std::vector<int>& candidates) {
  std::string problem = "no candidate ports";
  for (int port : candidates)
    if (try_port(port, problem)) return;
  throw std::runtime_error("no free udpm port among the candidates; last: " + problem);
}

UdpmReservation::~UdpmReservation() {
  if (lock_fd_ >= 0) close(lock_fd_);  // releases the flock
}

// ---- Pipeline ---------------------------------------------------------------------------------

Pipeline::Pipeline(const Programs& programs, PipelineOptions options)
    : programs_(programs), options_(std::move(options)) {
  if (options_.url.empty()) {
    reservation_ = std::make_unique<UdpmReservation>();
    options_.url = reservation_->url();
  }
  bus_ = std::make_unique<Bus>(options_.url);
  const std::string log = options_.log_dir + "/" + options_.name;
  sim_ = std::make_unique<Process>(options_.name + "/sim", programs_.sim(options_.url), log + "-sim.log");
  controller_ = std::make_unique<Process>(options_.name + "/controller",
                                          programs_.controller(options_.url, options_.store, options_.framings),
                                          log + "-controller.log");
  // Ready: the sim publishes states and the controller publishes its status.
  const auto deadline = Clock::now() + options_.ready_timeout;
  while (!(bus_->latest_state() && bus_->latest_status())) {
    check_alive();
    throw_if_interrupted();
    if (Clock::now() > deadline)
      fail(std::string("no ") + (bus_->latest_state() ? "controller status" : "arm state") + " on " + options_.url +
           " within " + std::to_string(options_.ready_timeout.count()) + " ms");
    std::this_thread::sleep_for(10ms);
  }
}

Pipeline::~Pipeline() {
  try {
    stop();
  } catch (...) {
  }
}

void Pipeline::stop() {
  if (controller_) controller_->stop();
  if (recorder_) recorder_->stop();
  if (sim_) sim_->stop();
}

void Pipeline::fail(const std::string& what) {
  std::string msg = options_.name + ": " + what;
  for (Process* p : {sim_.get(), controller_.get(), recorder_.get()}) {
    if (p == nullptr) continue;
    msg += "\n--- " + p->name() + " (" + p->command_line() + ")" +
           (p->exit_status() ? " exited with " + std::to_string(*p->exit_status()) : std::string(" running")) +
           ", log tail:\n" + p->log_tail(1500);
  }
  throw std::runtime_error(msg);
}

void Pipeline::check_alive() {
  for (Process* p : {sim_.get(), controller_.get(), recorder_.get()}) {
    if (p != nullptr && !p->running())
      fail(p->name() + " exited unexpectedly with status " + std::to_string(*p->exit_status()));
  }
}

void Pipeline::set_mode(int mode, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  auto next_send = Clock::now();
  for (;;) {
    const auto st = bus_->latest_status();
    if (st && st->mode == mode) return;
    if (Clock::now() >= next_send) {
      bus_->publish_mode(mode);
      next_send = Clock::now() + 300ms;
    }
    check_alive();
    throw_if_interrupted();
    if (Clock::now() > deadline) fail("controller did not report mode " + std::to_string(mode));
    std::this_thread::sleep_for(5ms);
  }
}

void Pipeline::start_recorder(const std::string& store) {
  recorder_ = std::make_unique<Process>(options_.name + "/recorder", programs_.recorder(options_.url, store),
                                        options_.log_dir + "/" + options_.name + "-recorder.log");
  std::this_thread::sleep_for(300ms);  // let it subscribe before the first demonstration begins
  check_alive();
}

void Pipeline::stop_recorder() {
  if (recorder_) {
    const int rc = recorder_->stop(10s);
    if (rc != 0 && rc != 128 + 15) fail("recorder exited with status " + std::to_string(rc) + " on stop");
    recorder_.reset();
  }
}

void Pipeline::run_teacher(const std::string& tasks, int demos_per_task, std::uint64_t seed, const std::string& csv,
                           std::chrono::seconds timeout, const std::function<void(int)>& on_demo_end) {
  Process teacher(options_.name + "/teacher", programs_.teacher(options_.url, tasks, demos_per_task, seed, csv),
                  options_.log_dir + "/" + options_.name + "-teacher.log");
  const auto deadline = Clock::now() + timeout;
  int ends = 0;
  for (;;) {
    const Bus::Batch b = bus_->wait_drain(50ms);
    for (const auto& [type, id] : b.demo_events) {
      (void)id;
      if (type == ilogmr::demo_event_t::END) on_demo_end(++ends);
    }
    if (const auto rc = teacher.wait_for(0ms)) {
      if (*rc != 0)
        fail("teacher exited with status " + std::to_string(*rc) + "; teacher log tail:\n" + teacher.log_tail(2000));
      return;
    }
    check_alive();
    throw_if_interrupted();
    if (Clock::now() > deadline) fail("teacher did not finish within " + std::to_string(timeout.count()) + " s");
  }
}

void Pipeline::wait_controller_demos(std::int64_t demos, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const auto st = bus_->latest_status();
    if (st && st->demos >= demos) return;
    check_alive();
    throw_if_interrupted();
    if (Clock::now() > deadline)
      fail("controller reports " + std::to_string(st ? st->demos : -1) + " demonstrations, expected " +
           std::to_string(demos));
    std::this_thread::sleep_for(20ms);
  }
}

namespace {
// The controller's statuses (framing weights, tick figures) and commands that answer the
// episode's first `steps` states, the first of which has sequence number first_seq.
void add_controller_feedback(const Bus::Batch& b, std::int64_t first_seq, int steps, EpisodeData& ep) {
  for (const StatusRecord& r : b.statuses) {
    if (r.last_state_seq < first_seq || r.msg.mode != ilogmr::controller_mode_t::REPRODUCE) continue;
    const int step = static_cast<int>(r.last_state_seq - first_seq);
    if (step >= steps) continue;
    std::array<double, 4> w{};
    for (int f = 0; f < 4; ++f) w[static_cast<std::size_t>(f)] = r.msg.framing_weight[f];
    ep.weight_step.push_back(step);
    ep.weights.push_back(w);
    ep.num_framings = r.msg.num_framings;
    ep.tick_us.push_back(r.msg.tick_compute_us);
    ep.tick_p99_us.push_back(r.msg.tick_compute_p99_us);
    ep.tick_max_us.push_back(r.msg.tick_compute_max_us);
    ep.tick_cpu_episode_max_us.push_back(r.msg.tick_cpu_episode_max_us);
  }
  for (const CommandRecord& c : b.commands) {
    if (c.state_seq < first_seq || c.state_seq >= first_seq + steps) continue;
    ++ep.commands;
    if (c.flags & ilogmr::velocity_command_t::FLAG_VALID) ++ep.commands_valid;
    if (c.flags & ilogmr::velocity_command_t::FLAG_CLAMPED) ++ep.commands_clamped;
    if (c.latency_us >= 0.0) ep.latency_us.push_back(c.latency_us);
  }
}
}  // namespace

EpisodeData Pipeline::run_episode(const Scene& scene, int steps) {
  EpisodeData ep;
  const auto t_begin = Clock::now();
  const auto prev = bus_->latest_state();
  const std::int64_t last_episode = prev ? prev->episode : -1;
  bus_->drain();
  bus_->publish_reset(scene.object, scene.start);
  auto next_resend = Clock::now() + 1000ms;
  auto last_progress = Clock::now();
  std::int64_t episode = -1, first_seq = -1;
  ep.traj.hand.reserve(static_cast<std::size_t>(steps));
  std::int64_t first_utime = 0;
  while (static_cast<int>(ep.traj.hand.size()) < steps) {
    const Bus::Batch b = bus_->wait_drain(100ms);
    for (const StateRecord& s : b.states) {
      if (episode < 0 && s.episode > last_episode) {
        episode = s.episode;
        first_seq = s.seq;
        first_utime = s.utime;
        ep.traj.start = s.start;
        ep.traj.object = s.object;
      }
      if (s.episode != episode || static_cast<int>(ep.traj.hand.size()) >= steps) continue;
      ep.traj.hand.push_back(s.hand);
      ep.traj.t.push_back(static_cast<double>(s.utime - first_utime) * 1e-6);
      last_progress = Clock::now();
    }
    if (episode >= 0) {
      add_controller_feedback(b, first_seq, steps, ep);
    } else if (Clock::now() > next_resend) {
      bus_->publish_reset(scene.object, scene.start);  // lost on the bus: ask again
      next_resend = Clock::now() + 1000ms;
    }
    throw_if_interrupted();
    if (Clock::now() - last_progress > 10s) {
      check_alive();
      fail(episode < 0 ? "the sim did not apply the scene reset within 10 s"
                       : "no state for 10 s during a reproduction (step " + std::to_string(ep.traj.hand.size()) + ")");
    }
  }
  ep.wall_s = std::chrono::duration<double>(Clock::now() - t_begin).count();
  return ep;
}

}  // namespace ilogmr::runner
