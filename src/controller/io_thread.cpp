#include "controller/io_thread.hpp"

#include <poll.h>

#include <chrono>
#include <exception>
#include <stdexcept>

#include "protocol/channels.hpp"

namespace ilogmr::controller {

namespace {

std::int64_t monotonic_us() { return monotonic_ns() / 1000; }

void bump(std::atomic<std::int64_t>& c) { c.fetch_add(1, std::memory_order_relaxed); }

}  // namespace

IoThread::IoThread(const ControllerConfig& config, Exchange& exchange, Learner& learner)
    : config_(config),
      ex_(exchange),
      learner_(learner),
      command_channel_(channels::kCommand),
      status_channel_(channels::kStatus),
      gate_(config.watchdog_timeout_us()) {}

IoThread::~IoThread() {
  if (thread_.joinable()) thread_.join();
}

void IoThread::start(lcm::LCM& input, lcm::LCM& output, bool handle_input) {
  input_ = &input;
  output_ = &output;
  handle_input_ = handle_input;
  input_is_file_ = handle_input && config_.url.rfind("file://", 0) == 0;
  mode_before_teach_ = ex_.mode.load();
  subs_[0] = input.subscribe(channels::kState, &IoThread::on_state, this);
  subs_[1] = input.subscribe(channels::kMode, &IoThread::on_mode, this);
  subs_[2] = input.subscribe(channels::kDemoEvent, &IoThread::on_event, this);
  subs_[3] = input.subscribe(channels::kSample, &IoThread::on_sample, this);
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
  return c;
}

void IoThread::reject(Rejection r) { bump(rejected_[static_cast<std::size_t>(r)]); }

void IoThread::run() {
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
    if (poll_input && (fds[1].revents & (POLLIN | POLLERR | POLLHUP)) != 0) {
      for (int i = 0; i < 256; ++i) {  // a burst, bounded so publishing keeps up
        const int r = input_->handleTimeout(0);
        if (r > 0) continue;
        if (r < 0) {
          if (input_is_file_) {
            ex_.input_ended.store(true, std::memory_order_release);
            ex_.control_wakeup.post();
          } else {
            bump(lcm_errors_);
          }
        }
        break;
      }
    }
    publish_commands();
    publish_status();
    if (last_round) break;
  }
}

void IoThread::publish_commands() {
  velocity_command_t cmd;
  while (ex_.commands.pop(cmd)) {
    if (command_buf_.encode(cmd) && output_->publish(command_channel_, command_buf_.data(), command_buf_.size()) == 0) {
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
  st.rejected_samples = learner_.counts().refused();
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

void IoThread::handle_state(const lcm::ReceiveBuffer* rbuf) {
  const std::int64_t now_us = monotonic_us();
  const std::int64_t resyncs_before = gate_.resyncs();
  const Rejection r = gate_.admit_bytes(rbuf->data, rbuf->data_size, now_us, state_in_);
  if (r != Rejection::kNone) {
    reject(r);
    return;
  }
  if (gate_.resyncs() != resyncs_before) bump(resyncs_);
  bump(states_);
  StateSlot slot;
  slot.state = state_in_;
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
    if (!decode_exact(rbuf->data, rbuf->data_size, mode_in_)) return reject(Rejection::kDecode);
    const std::int32_t m = mode_in_.mode;
    if (m != controller_mode_t::IDLE && m != controller_mode_t::TEACH && m != controller_mode_t::REPRODUCE) {
      return reject(Rejection::kSize);
    }
    teaching_ = false;  // an explicit request overrides a demonstration's automatic TEACH
    mode_before_teach_ = m;
    set_mode(m);
    bump(modes_);
  } catch (...) {
    bump(callback_errors_);
  }
}

void IoThread::on_event(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    if (!decode_exact(rbuf->data, rbuf->data_size, event_in_)) return reject(Rejection::kDecode);
    switch (event_in_.type) {
      case demo_event_t::BEGIN:
        if (!teaching_) mode_before_teach_ = ex_.mode.load(std::memory_order_relaxed);
        teaching_ = true;
        set_mode(controller_mode_t::TEACH);
        break;
      case demo_event_t::END:
      case demo_event_t::CANCEL:
        if (teaching_) set_mode(mode_before_teach_);
        teaching_ = false;
        break;
      case demo_event_t::DELETED:
        if (event_in_.demo_id < 0) return reject(Rejection::kSize);
        learner_.submit_delete(event_in_.demo_id);
        break;
      default: return reject(Rejection::kSize);
    }
    bump(events_);
  } catch (...) {
    bump(callback_errors_);
  }
}

void IoThread::on_sample(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    if (!decode_exact(rbuf->data, rbuf->data_size, sample_in_)) return reject(Rejection::kDecode);
    const Rejection r = check_sample_values(sample_in_, config_.max_samples_per_demo);
    if (r != Rejection::kNone) return reject(r);
    if (learner_.submit_sample(sample_in_)) bump(samples_);  // a full queue is counted by the learner
  } catch (...) {
    bump(callback_errors_);
  }
}

}  // namespace ilogmr::controller
