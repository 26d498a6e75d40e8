#include "controller/io_thread.hpp"

#include <dirent.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "controller/realtime.hpp"
#include "protocol/channels.hpp"

namespace ilogmr::controller {

namespace {

std::int64_t monotonic_us() { return monotonic_ns() / 1000; }

void bump(std::atomic<std::int64_t>& c) { c.fetch_add(1, std::memory_order_relaxed); }

constexpr std::size_t kMaxAnnounced = 1024;   // COMMITTED demonstrations remembered (oldest dropped)
constexpr double kLearnBurstS = 2.0;          // [s] of the learning rate that may come at once
constexpr std::int64_t kBurstNs = 2'000'000;  // [ns] of input handling between two looks at the ticks' commands
constexpr int kPublishEvery = 16;             // [-] messages handled between two publications of queued commands

// The SCHED_FIFO priority of the I/O side: one below the control thread's, so it never preempts it.
int io_priority(int control_priority) { return control_priority > 1 ? control_priority - 1 : control_priority; }

// Datagrams the kernel dropped on this process's UDP sockets (the drops column of
// /proc/self/net/udp{,6} for the sockets among /proc/self/fd); -1 if unknown.
std::int64_t kernel_udp_drops() {
  std::set<std::string> inodes;
  if (DIR* d = opendir("/proc/self/fd")) {
    while (const dirent* e = readdir(d)) {
      char link[64] = {};
      const std::string path = std::string("/proc/self/fd/") + e->d_name;
      const ssize_t n = readlink(path.c_str(), link, sizeof link - 1);
      const std::string l(link, n > 0 ? static_cast<std::size_t>(n) : 0);
      if (l.rfind("socket:[", 0) == 0) inodes.insert(l.substr(8, l.size() - 9));
    }
    closedir(d);
  }
  std::int64_t drops = -1;
  for (const char* table : {"/proc/self/net/udp", "/proc/self/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string col[13];
      for (std::string& c : col) f >> c;  // sl local rem st queues tr retr uid timeout inode ref ptr drops
      if (inodes.count(col[9]) == 0) continue;
      drops = std::max<std::int64_t>(drops, 0) + std::atoll(col[12].c_str());
    }
  }
  return drops;
}

// A random 64-bit id, never 0.
std::int64_t draw_instance_id() {
  std::random_device rd;
  std::uint64_t v = 0;
  while (v == 0) v = (static_cast<std::uint64_t>(rd()) << 32) ^ static_cast<std::uint64_t>(rd());
  return static_cast<std::int64_t>(v);
}

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

IoThread::IoThread(const ControllerConfig& config, Exchange& exchange, Learner& learner)
    : config_(config),
      ex_(exchange),
      learner_(learner),
      command_channel_(config.generic ? channels::kTaskCommand : channels::kCommand),
      status_channel_(channels::kStatus),
      gate_(config.watchdog_timeout_us()),
      learn_tokens_(config.max_learn_rate * kLearnBurstS),
      instance_id_(draw_instance_id()) {}

IoThread::~IoThread() {
  if (thread_.joinable()) thread_.join();
}

void IoThread::start(lcm::LCM& input, lcm::LCM& output, bool handle_input) {
  input_ = &input;
  output_ = &output;
  handle_input_ = handle_input;
  input_is_file_ = handle_input && config_.url.rfind("file://", 0) == 0;
  mode_before_teach_ = ex_.mode.load();
  // LCM's udpm receive thread starts at the first subscription and inherits this thread's
  // scheduling: with --sched-fifo it runs SCHED_FIFO just below the control thread, so that a
  // busy machine does not make the kernel drop the good states among a flood.
  int policy = SCHED_OTHER;
  sched_param before{};
  const bool raised = config_.sched_fifo > 0 && handle_input &&
                      pthread_getschedparam(pthread_self(), &policy, &before) == 0 &&
                      set_fifo_priority(pthread_self(), io_priority(config_.sched_fifo)).empty();
  subs_[0] = config_.generic ? input.subscribe(channels::kTaskState, &IoThread::on_state, this)
                             : input.subscribe(channels::kState, &IoThread::on_state, this);
  if (raised) pthread_setschedparam(pthread_self(), policy, &before);
  subs_[1] = input.subscribe(channels::kMode, &IoThread::on_mode, this);
  subs_[2] = input.subscribe(channels::kDemoEvent, &IoThread::on_event, this);
  subs_[3] = config_.generic ? input.subscribe(channels::kTaskSample, &IoThread::on_task_sample, this)
                             : input.subscribe(channels::kSample, &IoThread::on_sample, this);
  // Other controllers' statuses (a file:// replay holds the recorded controller's: not another one).
  subs_[4] = input.subscribe(channels::kStatus, &IoThread::on_status, this);
  for (lcm::Subscription* s : subs_)
    if (s == nullptr) {
      unsubscribe();
      throw std::runtime_error("cannot subscribe on LCM URL '" + config_.url + "' (see the LCM message above)");
    }
  // LCM drops messages beyond a subscription's queue (default 30) when handle() falls behind:
  // a recorder publishes a whole demonstration's samples in one burst, and a lockstep or
  // file:// replay can deliver states faster than one tick each. None of these may be lost.
  subs_[0]->setQueueCapacity(10'000);
  subs_[1]->setQueueCapacity(1'000);
  subs_[2]->setQueueCapacity(1'000);
  subs_[3]->setQueueCapacity(200'000);
  subs_[4]->setQueueCapacity(100);
  thread_ = std::thread([this] { run(); });
}

void IoThread::unsubscribe() {
  if (input_ == nullptr) return;
  for (auto*& s : subs_) {
    if (s != nullptr) input_->unsubscribe(s);
    s = nullptr;
  }
}

void IoThread::join() {
  if (thread_.joinable()) thread_.join();
}

IoCounts IoThread::counts() const {
  IoCounts c;
  for (std::size_t i = 0; i < rejected_.size(); ++i) c.rejected[i] = rejected_[i].load(std::memory_order_relaxed);
  c.states = states_.load(std::memory_order_relaxed);
  c.samples = samples_.load(std::memory_order_relaxed);
  c.modes = modes_.load(std::memory_order_relaxed);
  c.events = events_.load(std::memory_order_relaxed);
  c.commands_published = commands_published_.load(std::memory_order_relaxed);
  c.status_published = status_published_.load(std::memory_order_relaxed);
  c.publish_failures = publish_failures_.load(std::memory_order_relaxed);
  c.callback_errors = callback_errors_.load(std::memory_order_relaxed);
  c.lcm_errors = lcm_errors_.load(std::memory_order_relaxed);
  c.backpressure_waits = backpressure_waits_.load(std::memory_order_relaxed);
  c.states_dropped = states_dropped_.load(std::memory_order_relaxed);
  c.resyncs = resyncs_.load(std::memory_order_relaxed);
  c.rejected_implausible = rejected_implausible_.load(std::memory_order_relaxed);
  c.rejected_too_fast = rejected_too_fast_.load(std::memory_order_relaxed);
  c.rejected_uncommitted = rejected_uncommitted_.load(std::memory_order_relaxed);
  c.rejected_rate = rejected_rate_.load(std::memory_order_relaxed);
  c.rejected_events = rejected_events_.load(std::memory_order_relaxed);
  c.commits_announced = commits_announced_.load(std::memory_order_relaxed);
  c.teach_timeouts = teach_timeouts_.load(std::memory_order_relaxed);
  c.other_controller_stops = other_controller_stops_.load(std::memory_order_relaxed);
  c.other_statuses = other_statuses_.load(std::memory_order_relaxed);
  c.received = received_.load(std::memory_order_relaxed);
  c.rejected_length = rejected_length_.load(std::memory_order_relaxed);
  c.rejected_fingerprint = rejected_fingerprint_.load(std::memory_order_relaxed);
  return c;
}

void IoThread::reject(Rejection r) { bump(rejected_[static_cast<std::size_t>(r)]); }

// Size and fingerprint first: a message of the wrong size or type is counted and refused
// without decoding (all three count as decode rejections in the status).
template <class Msg>
bool IoThread::decode_input(const lcm::ReceiveBuffer* rbuf, Msg& out) {
  bump(received_);
  switch (decode_checked(rbuf->data, rbuf->data_size, out)) {
    case DecodeResult::kOk: return true;
    case DecodeResult::kLength: bump(rejected_length_); break;
    case DecodeResult::kFingerprint: bump(rejected_fingerprint_); break;
    case DecodeResult::kDecode: break;
  }
  reject(Rejection::kDecode);
  return false;
}

// A burst of input handling, bounded in time, publishing the ticks' commands as it goes: a flood
// of messages delays no command by more than a few messages' handling.
void IoThread::drain_input() {
  const std::int64_t end_ns = monotonic_ns() + kBurstNs;
  for (int i = 1;; ++i) {
    const int r = input_->handleTimeout(0);
    if (r < 0) {
      if (input_is_file_) {
        ex_.input_ended.store(true, std::memory_order_release);
        ex_.control_wakeup.post();
      } else {
        bump(lcm_errors_);
      }
    }
    if (r <= 0) break;
    if (i % kPublishEvery == 0) {
      publish_commands();
      if (monotonic_ns() >= end_ns) break;
    }
  }
}

// What the input side refused before decoding and what the kernel dropped (stderr, at exit).
void IoThread::report_input() const {
  const IoCounts c = counts();
  const std::int64_t drops = kernel_udp_drops();
  if (c.rejected_length == 0 && c.rejected_fingerprint == 0 && drops <= 0 && fifo_note_.empty()) return;
  std::fprintf(stderr,
               "ilogmr-controller: input: %lld messages received; refused before decoding: %lld of a wrong size, "
               "%lld of another type's fingerprint; datagrams dropped by the kernel on this process's sockets: "
               "%lld%s%s\n",
               static_cast<long long>(c.received), static_cast<long long>(c.rejected_length),
               static_cast<long long>(c.rejected_fingerprint), static_cast<long long>(drops),
               fifo_note_.empty() ? "" : "; ", fifo_note_.c_str());
}

void IoThread::run() {
  if (config_.sched_fifo > 0) {
    const std::string w = set_fifo_priority(pthread_self(), io_priority(config_.sched_fifo));
    if (!w.empty()) fifo_note_ = "I/O thread: " + w;
  }
  pollfd fds[2];
  for (;;) {
    // Read control_done before draining: everything queued before it was set gets published.
    const bool last_round = ex_.control_done.load(std::memory_order_acquire);
    nfds_t n = 0;
    fds[n++] = pollfd{ex_.io_wakeup.fd(), POLLIN, 0};
    const bool poll_input = handle_input_ && !ex_.input_ended.load(std::memory_order_relaxed) && !last_round;
    if (poll_input) fds[n++] = pollfd{input_->getFileno(), POLLIN, 0};
    if (!last_round) poll(fds, n, 5);
    if ((fds[0].revents & POLLIN) != 0) ex_.io_wakeup.drain();
    if (handle_input_) check_teach_timeout(monotonic_us());  // this thread runs the callbacks
    if (poll_input && (fds[1].revents & (POLLIN | POLLERR | POLLHUP)) != 0) drain_input();
    publish_commands();
    publish_status();
    if (last_round) break;
  }
  if (handle_input_ && !input_is_file_) report_input();
}

// The generic path publishes the task_command_t as it is; the arm's, as the velocity_command_t of
// its first two velocity and four covariance entries (the values the tick computed, unchanged).
void IoThread::publish_commands() {
  task_command_t cmd;
  while (ex_.commands.pop(cmd)) {
    bool encoded = false;
    if (config_.generic) {
      encoded = task_command_buf_.encode(cmd);
    } else {
      velocity_command_t arm{};
      arm.utime = cmd.utime;
      arm.state_seq = cmd.state_seq;
      for (int i = 0; i < 2; ++i) arm.velocity[i] = cmd.velocity[i];
      for (int i = 0; i < 4; ++i) arm.covariance[i] = cmd.covariance[i];
      arm.flags = cmd.flags;
      encoded = command_buf_.encode(arm);
    }
    const auto& buf = config_.generic ? task_command_buf_.data() : command_buf_.data();
    const auto size = config_.generic ? task_command_buf_.size() : command_buf_.size();
    if (encoded && output_->publish(command_channel_, buf, size) == 0) {
      bump(commands_published_);
    } else {
      bump(publish_failures_);
    }
  }
}

void IoThread::publish_status() {
  controller_status_t st;
  std::uint64_t version = 0;
  if (ex_.status.version() == status_version_ || !ex_.status.read(st, &version) || version == status_version_) return;
  status_version_ = version;
  st.utime = wall_utime();
  st.commands = commands_published_.load(std::memory_order_relaxed);
  st.rejected_decode = rejected_[static_cast<std::size_t>(Rejection::kDecode)].load(std::memory_order_relaxed);
  st.rejected_nonfinite = rejected_[static_cast<std::size_t>(Rejection::kNonFinite)].load(std::memory_order_relaxed);
  st.rejected_size = rejected_[static_cast<std::size_t>(Rejection::kSize)].load(std::memory_order_relaxed);
  st.rejected_out_of_order =
      rejected_[static_cast<std::size_t>(Rejection::kOutOfOrder)].load(std::memory_order_relaxed);
  st.rejected_repeated = rejected_[static_cast<std::size_t>(Rejection::kRepeated)].load(std::memory_order_relaxed);
  const LearnerCounts lc = learner_.counts();
  const IoCounts io = counts();
  st.rejected_samples = lc.refused() + io.refused_samples();
  st.instance_id = instance_id_;
  st.rejected_implausible = io.rejected_implausible + lc.implausible;
  st.rejected_too_fast = io.rejected_too_fast;
  st.rejected_uncommitted = io.rejected_uncommitted;
  st.rejected_rate = io.rejected_rate;
  st.rejected_events = io.rejected_events;
  st.teach_timeouts = io.teach_timeouts;
  st.stop_reason = stop_reason_.load(std::memory_order_relaxed);
  st.other_instance_id = other_instance_id_.load(std::memory_order_relaxed);
  st.store_size = learner_.store_size();
  st.demos = learner_.demos();
  if (status_buf_.encode(st) && output_->publish(status_channel_, status_buf_.data(), status_buf_.size()) == 0) {
    bump(status_published_);
  } else {
    bump(publish_failures_);
  }
}

void IoThread::on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    handle_state(rbuf);
  } catch (...) {
    bump(callback_errors_);
  }
}

// The generic path: a task_state_t of the space's dim and points, its stream fields into the
// slot's arm_state_t (what the tick's episode logic reads), its points into slot.positions.
bool IoThread::admit_task_state(const lcm::ReceiveBuffer* rbuf, std::int64_t now_us, StateSlot& slot) {
  if (!decode_input(rbuf, task_state_in_)) return false;
  const int dim = config_.space.dim;
  const int points = static_cast<int>(config_.space.points.size());
  const Rejection r = gate_.admit(task_state_in_, dim, points, now_us);
  if (r != Rejection::kNone) {
    reject(r);
    return false;
  }
  slot.state = arm_state_t{};
  slot.state.utime = task_state_in_.utime;
  slot.state.seq = task_state_in_.seq;
  slot.state.episode_id = task_state_in_.episode_id;
  std::copy(task_state_in_.position, task_state_in_.position + dim * points, slot.positions.begin());
  return true;
}

void IoThread::handle_state(const lcm::ReceiveBuffer* rbuf) {
  const std::int64_t now_us = monotonic_us();
  check_teach_timeout(now_us);
  const std::int64_t resyncs_before = gate_.resyncs();
  StateSlot slot;
  if (config_.generic) {
    if (!admit_task_state(rbuf, now_us, slot)) return;
  } else {
    if (!decode_input(rbuf, state_in_)) return;
    const Rejection r = gate_.admit(state_in_, now_us);
    if (r != Rejection::kNone) {
      reject(r);
      return;
    }
    slot.state = state_in_;
  }
  if (gate_.resyncs() != resyncs_before) bump(resyncs_);
  bump(states_);
  slot.arrival_us = now_us;
  slot.mode = ex_.mode.load(std::memory_order_relaxed);
  if (!config_.lockstep) {
    ex_.latest_state.write(slot);
    return;
  }
  // Lockstep: every state gets its tick, in order. A full queue holds the producer back (this is
  // not the control thread); while waiting, this thread keeps publishing what the ticks produce.
  bool waited = false;
  while (!ex_.state_queue.push(slot)) {
    if (ex_.control_done.load(std::memory_order_acquire)) {
      bump(states_dropped_);
      return;
    }
    if (!waited) bump(backpressure_waits_);
    waited = true;
    ex_.control_wakeup.post();
    if (handle_input_) publish_commands();
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ex_.control_wakeup.post();
}

void IoThread::set_mode(std::int32_t mode) { ex_.mode.store(mode, std::memory_order_relaxed); }

void IoThread::on_mode(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    if (!decode_input(rbuf, mode_in_)) return;
    const std::int32_t m = mode_in_.mode;
    if (m != controller_mode_t::IDLE && m != controller_mode_t::TEACH && m != controller_mode_t::REPRODUCE) {
      return reject(Rejection::kSize);
    }
    teaching_ = false;  // an explicit request overrides a demonstration's automatic TEACH
    mode_before_teach_ = m;
    if (m == controller_mode_t::REPRODUCE) stop_reason_.store(controller_status_t::STOP_NONE);
    set_mode(m);
    bump(modes_);
  } catch (...) {
    bump(callback_errors_);
  }
}

void IoThread::end_teach() {
  if (teaching_) set_mode(mode_before_teach_);
  teaching_ = false;
}

void IoThread::check_teach_timeout(std::int64_t now_us) {
  if (!teaching_ || config_.teach_timeout_s <= 0.0) return;
  if (static_cast<double>(now_us - teach_since_us_) * 1e-6 < config_.teach_timeout_s) return;
  end_teach();  // the demonstrator is gone: as if it had cancelled
  bump(teach_timeouts_);
  std::fprintf(stderr, "ilogmr-controller: no END within %g s of BEGIN: demonstration cancelled, teach mode ended\n",
               config_.teach_timeout_s);
}

void IoThread::on_event(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    const std::int64_t now_us = monotonic_us();
    check_teach_timeout(now_us);
    if (!decode_input(rbuf, event_in_)) return;
    switch (event_in_.type) {
      case demo_event_t::BEGIN:
        if (!teaching_) mode_before_teach_ = ex_.mode.load(std::memory_order_relaxed);
        teaching_ = true;
        teach_since_us_ = now_us;
        set_mode(controller_mode_t::TEACH);
        break;
      case demo_event_t::END:
      case demo_event_t::CANCEL: end_teach(); break;
      case demo_event_t::DELETED:
        if (event_in_.demo_id < 0) return reject(Rejection::kSize);
        announced_.erase(event_in_.demo_id);
        learner_.submit_delete(event_in_.demo_id);
        break;
      case demo_event_t::COMMITTED:
        if (event_in_.demo_id < 0 || event_in_.count < 1 || event_in_.count > config_.max_samples_per_demo) {
          bump(rejected_events_);
          return reject(Rejection::kSize);
        }
        announce(event_in_);
        break;
      default: return reject(Rejection::kSize);
    }
    bump(events_);
  } catch (...) {
    bump(callback_errors_);
  }
}

// The first COMMITTED of an id wins; the same announcement again refreshes it.
void IoThread::announce(const demo_event_t& e) {
  const std::int64_t now_us = monotonic_us();
  auto it = announced_.find(e.demo_id);
  if (it != announced_.end()) {
    if (it->second.count != e.count || it->second.source_id != e.source_id) {
      bump(rejected_events_);
      return;
    }
    it->second.announced_us = now_us;
    bump(commits_announced_);
    return;
  }
  if (announced_.size() >= kMaxAnnounced) {  // forget the oldest announcement
    auto oldest = announced_.begin();
    for (auto a = announced_.begin(); a != announced_.end(); ++a)
      if (a->second.announced_us < oldest->second.announced_us) oldest = a;
    announced_.erase(oldest);
  }
  announced_[e.demo_id] = Announced{e.count, e.source_id, now_us};
  bump(commits_announced_);
}

bool IoThread::take_learning_token(std::int64_t now_us) {
  if (config_.max_learn_rate <= 0.0) return true;
  const double depth = config_.max_learn_rate * kLearnBurstS;
  learn_tokens_ += static_cast<double>(now_us - learn_refill_us_) * 1e-6 * config_.max_learn_rate;
  if (learn_tokens_ > depth || learn_refill_us_ == 0) learn_tokens_ = depth;
  learn_refill_us_ = now_us;
  if (learn_tokens_ < 1.0) return false;
  learn_tokens_ -= 1.0;
  return true;
}

void IoThread::handle_sample() {
  const demo_sample_t& s = sample_in_;
  // Values first (a finite position beyond the bounds, a hand faster than a hand), then the
  // message checks, then whether a recorder committed it, then the rate.
  if (all_finite(s.state, 8) && all_finite(s.velocity, 2)) {
    for (double v : s.state) {
      if (!bounds_.position(v)) return bump(rejected_implausible_);
    }
    if (std::hypot(s.velocity[0], s.velocity[1]) > config_.max_sample_speed_factor * config_.limits.max_speed) {
      return bump(rejected_too_fast_);
    }
  }
  const Rejection r = check_sample_values(s, config_.max_samples_per_demo);
  if (r != Rejection::kNone) return reject(r);
  const auto it = announced_.find(s.demo_id);
  if (it == announced_.end() || it->second.count != s.count || it->second.source_id != s.source_id) {
    return bump(rejected_uncommitted_);
  }
  if (!take_learning_token(monotonic_us())) return bump(rejected_rate_);
  if (learner_.submit_sample(s)) bump(samples_);  // a full queue is counted by the learner
}

void IoThread::on_sample(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    check_teach_timeout(monotonic_us());
    if (!decode_input(rbuf, sample_in_)) return;
    handle_sample();
  } catch (...) {
    bump(callback_errors_);
  }
}

// The generic path's samples: the same admission as handle_sample's (values, announcement, rate),
// then x from the sample's points by the space's make_state.
void IoThread::handle_task_sample() {
  const task_sample_t& s = task_sample_in_;
  const int dim = config_.space.dim;
  const int points = static_cast<int>(config_.space.points.size());
  if (s.dim == dim && s.num_points == points && all_finite(s.position, dim * points) && all_finite(s.velocity, dim)) {
    for (int i = 0; i < dim * points; ++i) {
      if (!bounds_.position(s.position[i])) return bump(rejected_implausible_);
    }
    const double speed =
        dim == 3 ? std::hypot(s.velocity[0], s.velocity[1], s.velocity[2]) : std::hypot(s.velocity[0], s.velocity[1]);
    if (speed > config_.max_sample_speed_factor * config_.limits.max_speed) return bump(rejected_too_fast_);
  }
  const Rejection r = check_task_sample_values(s, dim, points, config_.max_samples_per_demo);
  if (r != Rejection::kNone) return reject(r);
  const auto it = announced_.find(s.demo_id);
  if (it == announced_.end() || it->second.count != s.count || it->second.source_id != s.source_id) {
    return bump(rejected_uncommitted_);
  }
  if (!take_learning_token(monotonic_us())) return bump(rejected_rate_);
  double x[kMaxStateDim] = {};
  config_.space.make_state(s.position, x);
  if (learner_.submit_xy(s.demo_id, s.index, s.count, x, s.velocity)) bump(samples_);
}

void IoThread::on_task_sample(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    check_teach_timeout(monotonic_us());
    if (!decode_input(rbuf, task_sample_in_)) return;
    handle_task_sample();
  } catch (...) {
    bump(callback_errors_);
  }
}

void IoThread::on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    // Undecodable statuses (an older controller's fingerprint) are not this controller's business.
    if (input_is_file_ || !decode_exact(rbuf->data, rbuf->data_size, status_in_)) return;
    if (status_in_.instance_id == instance_id_ || status_in_.instance_id == 0) return;
    bump(other_statuses_);
    if (status_in_.mode != controller_mode_t::REPRODUCE) return;
    const bool reproducing = ex_.mode.load(std::memory_order_relaxed) == controller_mode_t::REPRODUCE;
    const bool will_reproduce = teaching_ && mode_before_teach_ == controller_mode_t::REPRODUCE;
    if (!reproducing && !will_reproduce) return;
    // Two controllers commanding one arm: the one with the smaller instance id stops (the tick sends
    // one zero command, then nothing); the other hears it stop and goes on, so the arm keeps exactly
    // one controller whatever the order in which they heard each other. A REPRODUCE request resumes.
    if (status_in_.instance_id < instance_id_) return;
    other_instance_id_.store(status_in_.instance_id, std::memory_order_relaxed);
    stop_reason_.store(controller_status_t::STOP_OTHER_CONTROLLER, std::memory_order_relaxed);
    bump(other_controller_stops_);
    mode_before_teach_ = controller_mode_t::IDLE;
    if (reproducing) set_mode(controller_mode_t::IDLE);
    std::fprintf(stderr,
                 "ilogmr-controller: another controller (instance %016llx; this one is %016llx) commands on this "
                 "bus: stopped commanding (idle) so that one arm has one controller (the larger instance id goes "
                 "on); a mode request (reproduce) resumes\n",
                 static_cast<unsigned long long>(status_in_.instance_id),
                 static_cast<unsigned long long>(instance_id_));
  } catch (...) {
    bump(callback_errors_);
  }
}

}  // namespace ilogmr::controller
