#include "bus.hpp"

#include <future>
#include <stdexcept>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/scene_reset_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/clock.hpp"
#include "protocol/lcm_codec.hpp"
#include "protocol/udpm_port.hpp"

namespace ilogmr::runner {

namespace {
//! The URL, once its udpm port is known to be bindable (protocol/udpm_port.hpp).
const std::string& checked_url(const std::string& url) {
  require_udpm_port_free(url);
  return url;
}
}  // namespace

Bus::Bus(const std::string& url) : url_(url), lcm_(checked_url(url)) {
  if (!lcm_.good())
    throw std::runtime_error("LCM: cannot open " + url +
                             " (is there a multicast route? see tools/lib/multicast-route)");
  ring_seq_.fill(-1);
  // Subscribed from the thread that handles: with LCM 1.3.1 a receive setup that failed in one
  // thread makes a handle from another wait forever, and this destructor would never return.
  std::promise<void> subscribed;
  std::future<void> ready = subscribed.get_future();
  thread_ = std::thread([this, subscribed = std::move(subscribed)]() mutable {
    try {
      for (lcm::Subscription* s : {lcm_.subscribe(channels::kState, &Bus::on_state, this),
                                   lcm_.subscribe(channels::kStatus, &Bus::on_status, this),
                                   lcm_.subscribe(channels::kCommand, &Bus::on_command, this),
                                   lcm_.subscribe(channels::kDemoEvent, &Bus::on_event, this)}) {
        if (s == nullptr) throw std::runtime_error("LCM: cannot subscribe on " + url_ + " (see the LCM message above)");
      }
      subscribed.set_value();
    } catch (...) {
      subscribed.set_exception(std::current_exception());
      return;
    }
    loop();
  });
  try {
    ready.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

Bus::~Bus() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void Bus::loop() {
  while (!stop_.load()) lcm_.handleTimeout(20);
}

void Bus::publish_mode(int mode) {
  ilogmr::controller_mode_t m{};
  m.utime = wall_utime();
  m.mode = mode;
  lcm_.publish(channels::kMode, &m);
}

void Bus::publish_reset(const std::array<double, 2>& object, const std::array<double, 2>& start) {
  ilogmr::scene_reset_t r{};
  r.utime = wall_utime();
  r.object[0] = object[0];
  r.object[1] = object[1];
  r.start[0] = start[0];
  r.start[1] = start[1];
  lcm_.publish(channels::kReset, &r);
}

void Bus::on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    ilogmr::arm_state_t m{};
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    if (!decode_exact(rbuf->data, rbuf->data_size, m)) {
      ++rejected_;
      return;
    }
    StateRecord s;
    s.seq = m.seq;
    s.episode = m.episode_id;
    s.utime = m.utime;
    s.hand = {m.hand[0], m.hand[1]};
    s.start = {m.start[0], m.start[1]};
    s.object = {m.object[0], m.object[1]};
    const std::size_t slot = static_cast<std::size_t>(m.seq) % kRing;
    ring_seq_[slot] = m.seq;
    ring_time_[slot] = now;
    pending_.states.push_back(s);
    latest_state_ = s;
    ++states_received_;
    cv_.notify_all();
  } catch (...) {
  }
}

void Bus::on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    StatusRecord r{};
    std::lock_guard<std::mutex> lock(mu_);
    if (!decode_exact(rbuf->data, rbuf->data_size, r.msg)) {
      ++rejected_;
      return;
    }
    r.last_state_seq = latest_state_ ? latest_state_->seq : -1;
    latest_status_ = r.msg;
    pending_.statuses.push_back(r);
    cv_.notify_all();
  } catch (...) {
  }
}

void Bus::on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    ilogmr::velocity_command_t m{};
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    if (!decode_exact(rbuf->data, rbuf->data_size, m)) {
      ++rejected_;
      return;
    }
    CommandRecord c;
    c.state_seq = m.state_seq;
    c.velocity = {m.velocity[0], m.velocity[1]};
    c.flags = m.flags;
    if (m.state_seq >= 0) {
      const std::size_t slot = static_cast<std::size_t>(m.state_seq) % kRing;
      if (ring_seq_[slot] == m.state_seq)
        c.latency_us = std::chrono::duration<double, std::micro>(now - ring_time_[slot]).count();
    }
    pending_.commands.push_back(c);
    cv_.notify_all();
  } catch (...) {
  }
}

void Bus::on_event(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  try {
    ilogmr::demo_event_t m{};
    std::lock_guard<std::mutex> lock(mu_);
    if (!decode_exact(rbuf->data, rbuf->data_size, m)) {
      ++rejected_;
      return;
    }
    pending_.demo_events.emplace_back(m.type, m.demo_id);
    cv_.notify_all();
  } catch (...) {
  }
}

Bus::Batch Bus::drain() {
  std::lock_guard<std::mutex> lock(mu_);
  Batch out;
  std::swap(out, pending_);
  return out;
}

Bus::Batch Bus::wait_drain(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [this] {
    return !pending_.states.empty() || !pending_.statuses.empty() || !pending_.commands.empty() ||
           !pending_.demo_events.empty();
  });
  Batch out;
  std::swap(out, pending_);
  return out;
}

std::optional<StateRecord> Bus::latest_state() const {
  std::lock_guard<std::mutex> lock(mu_);
  return latest_state_;
}

std::optional<ilogmr::controller_status_t> Bus::latest_status() const {
  std::lock_guard<std::mutex> lock(mu_);
  return latest_status_;
}

std::int64_t Bus::states_received() const {
  std::lock_guard<std::mutex> lock(mu_);
  return states_received_;
}

std::int64_t Bus::rejected() const {
  std::lock_guard<std::mutex> lock(mu_);
  return rejected_;
}

}  // namespace ilogmr::runner
