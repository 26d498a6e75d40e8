#include "sim/sim_node.hpp"

#include <sys/select.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "protocol/channels.hpp"

namespace ilogmr::sim {
namespace {

bool finite2(const double v[2]) { return std::isfinite(v[0]) && std::isfinite(v[1]); }

}  // namespace

void SimNodeOptions::validate() const {
  if (!(rate_hz >= 1.0 && rate_hz <= 10000.0)) {
    throw std::invalid_argument("SimNodeOptions::rate_hz must be in [1, 10000] [Hz]");
  }
  if (lockstep_timeout_ms < 1 || lockstep_timeout_ms > 600000) {
    throw std::invalid_argument("SimNodeOptions::lockstep_timeout_ms must be in [1, 600000] [ms]");
  }
  if (command_timeout_ms < 1 || command_timeout_ms > 600000) {
    throw std::invalid_argument("SimNodeOptions::command_timeout_ms must be in [1, 600000] [ms]");
  }
  if (max_steps < 0) throw std::invalid_argument("SimNodeOptions::max_steps must be >= 0 (0: unlimited)");
  if (!std::isfinite(object[0]) || !std::isfinite(object[1])) {
    throw std::invalid_argument("SimNodeOptions::object must be finite [m]");
  }
  if (!std::isfinite(start[0]) || !std::isfinite(start[1])) {
    throw std::invalid_argument("SimNodeOptions::start must be finite [m]");
  }
  if (!(progress_period_s >= 0.0) || !std::isfinite(progress_period_s)) {
    throw std::invalid_argument("SimNodeOptions::progress_period_s must be >= 0 [s]");
  }
  ArmSimOptions a = arm;
  a.dt = 1.0 / rate_hz;
  a.validate();
}

static ArmSimOptions arm_options(const SimNodeOptions& o) {
  o.validate();
  ArmSimOptions a = o.arm;
  a.dt = 1.0 / o.rate_hz;
  return a;
}

SimNode::SimNode(lcm::LCM& lcm, const SimNodeOptions& options)
    : lcm_(lcm), options_(options), arm_(arm_options(options)), state_channel_(channels::kState) {
  if (!lcm_.good()) throw std::runtime_error("SimNode: the LCM instance is not usable (bad URL?)");
  dt_ = 1.0 / options_.rate_hz;
  const ResetReport r = arm_.reset(options_.object, options_.start);
  if (!r.ok) throw std::invalid_argument("SimNodeOptions::start has no posture within the joint limits");
  if (r.clamped) {
    std::fprintf(stderr, "ilogmr-sim: start (%.3f, %.3f) is out of reach; hand placed at (%.3f, %.3f)\n",
                 options_.start[0], options_.start[1], r.hand[0], r.hand[1]);
    ++counters_.resets_clamped;
  }
  command_sub_ = lcm_.subscribe(channels::kCommand, &SimNode::on_command, this);
  reset_sub_ = lcm_.subscribe(channels::kReset, &SimNode::on_reset, this);
  if (command_sub_ == nullptr || reset_sub_ == nullptr) {
    throw std::runtime_error("SimNode: LCM subscribe failed");
  }
  state_.num_joints = kNumJoints;
}

SimNode::~SimNode() {
  if (command_sub_ != nullptr) lcm_.unsubscribe(command_sub_);
  if (reset_sub_ != nullptr) lcm_.unsubscribe(reset_sub_);
}

void SimNode::on_command(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  try {
    if (!decode_exact(rbuf->data, rbuf->data_size, command_in_)) {
      ++counters_.bad_command_decode;
      return;
    }
    if (!finite2(command_in_.velocity)) {
      ++counters_.bad_command_value;
      return;
    }
    const std::int64_t s = command_in_.state_seq;
    const std::int64_t last = next_seq_ - 1;  // the latest state published
    const bool known = s >= episode_first_seq_ && s <= last;
    const bool ok = options_.lockstep ? (s == last) : (s == -1 || known);
    if (!ok) {
      ++counters_.stale_commands;
      return;
    }
    have_command_ = true;
    command_velocity_ = {command_in_.velocity[0], command_in_.velocity[1]};
    command_seq_ = s;
    command_received_ = Clock::now();
    ++counters_.commands_received;
  } catch (...) {
    ++counters_.bad_command_decode;  // never let an exception cross the C callback
  }
}

void SimNode::on_reset(const lcm::ReceiveBuffer* rbuf, const std::string& /*channel*/) {
  try {
    if (!decode_exact(rbuf->data, rbuf->data_size, reset_in_)) {
      ++counters_.bad_reset_decode;
      return;
    }
    if (!finite2(reset_in_.object) || !finite2(reset_in_.start)) {
      ++counters_.bad_reset_value;
      return;
    }
    reset_pending_ = true;  // the latest reset wins if several arrive before the next step
    reset_object_ = {reset_in_.object[0], reset_in_.object[1]};
    reset_start_ = {reset_in_.start[0], reset_in_.start[1]};
  } catch (...) {
    ++counters_.bad_reset_decode;
  }
}

bool SimNode::serve_until(Clock::time_point deadline, const std::atomic<bool>& stop, bool wait_for_command) {
  const int fd = lcm_.getFileno();
  for (;;) {
    if (stop.load(std::memory_order_relaxed)) return true;
    if (wait_for_command) {
      if (reset_pending_) return true;
      if (have_command_ && command_seq_ == next_seq_ - 1) return true;
    }
    const auto now = Clock::now();
    if (now >= deadline) return false;
    auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(deadline - now);
    if (remaining > std::chrono::milliseconds(20)) remaining = std::chrono::milliseconds(20);
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(remaining.count() / 1000000);
    tv.tv_usec = static_cast<suseconds_t>(remaining.count() % 1000000);
    const int rc = ::select(fd + 1, &fds, nullptr, nullptr, &tv);
    if (rc > 0 && FD_ISSET(fd, &fds)) lcm_.handle();
    // rc == 0: timeout slice; rc < 0 (EINTR from a signal): loop re-checks stop.
  }
}

void SimNode::publish_state() {
  const Vec2 h = arm_.hand();
  const Vec2 hv = arm_.hand_velocity();
  const Joints q = arm_.joint_angles();
  const Joints w = arm_.joint_velocities();
  state_.utime = std::llround(static_cast<double>(sim_ticks_) * dt_ * 1e6);
  state_.seq = next_seq_;
  state_.episode_id = episode_id_;
  for (int i = 0; i < 2; ++i) {
    state_.hand[i] = h[i];
    state_.hand_velocity[i] = hv[i];
    state_.start[i] = arm_.start()[i];
    state_.object[i] = arm_.object()[i];
  }
  state_.num_joints = kNumJoints;
  for (int i = 0; i < kNumJoints; ++i) {
    state_.joint_angle[i] = q[i];
    state_.joint_velocity[i] = w[i];
  }
  ++next_seq_;
  if (!out_.encode(state_) || lcm_.publish(state_channel_, out_.data(), out_.size()) != 0) {
    ++counters_.publish_failures;
    return;
  }
  ++counters_.published;
}

void SimNode::apply_reset() {
  reset_pending_ = false;
  const ResetReport r = arm_.reset(reset_object_, reset_start_);
  ++sim_ticks_;  // the sim clock never stands still, so utime strictly increases
  if (!r.ok) {
    ++counters_.bad_reset_value;
    return;
  }
  ++episode_id_;
  episode_first_seq_ = next_seq_;
  have_command_ = false;
  ++counters_.resets;
  if (r.clamped) ++counters_.resets_clamped;
}

void SimNode::advance(const Vec2& v, bool from_command) {
  const StepReport r = arm_.step(v);
  ++sim_ticks_;
  ++counters_.steps;
  if (from_command) ++counters_.commands_applied;
  if (r.hand_speed_clamped || r.limited_joints > 0 || r.joint_speed_scaled) ++counters_.clamped_steps;
}

void SimNode::progress(Clock::time_point now) {
  if (options_.quiet || options_.progress_period_s <= 0.0) return;
  if (now - last_progress_ < std::chrono::duration<double>(options_.progress_period_s)) return;
  last_progress_ = now;
  const Vec2 h = arm_.hand();
  std::printf(
      "ilogmr-sim: sim t=%.2f s, step %lld, episode %lld, hand (%.3f, %.3f), commands %lld, "
      "held %lld, rejected %lld\n",
      static_cast<double>(sim_ticks_) * dt_, static_cast<long long>(next_seq_ - 1), static_cast<long long>(episode_id_),
      h[0], h[1], static_cast<long long>(counters_.commands_applied),
      static_cast<long long>(counters_.command_timeouts + counters_.lockstep_timeouts),
      static_cast<long long>(counters_.rejected()));
  std::fflush(stdout);
}

SimNodeCounters SimNode::run(const std::atomic<bool>& stop) {
  const auto t0 = Clock::now();
  last_progress_ = t0;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt_));
  const auto lockstep_timeout = std::chrono::milliseconds(options_.lockstep_timeout_ms);
  const auto command_timeout = std::chrono::milliseconds(options_.command_timeout_ms);
  const std::int64_t first = next_seq_;
  auto done = [&] {
    return stop.load(std::memory_order_relaxed) ||
           (options_.max_steps > 0 && next_seq_ - first - 1 >= options_.max_steps);
  };

  publish_state();
  auto next = Clock::now();
  while (!done()) {
    if (options_.lockstep) {
      serve_until(Clock::now() + lockstep_timeout, stop, true);
      if (stop.load(std::memory_order_relaxed)) break;
      if (reset_pending_) {
        apply_reset();
      } else if (have_command_ && command_seq_ == next_seq_ - 1) {
        advance(command_velocity_, true);
      } else {
        ++counters_.lockstep_timeouts;
        advance({0.0, 0.0}, false);
      }
    } else {
      next += period;
      const auto now = Clock::now();
      if (now > next) {
        ++counters_.overruns;
        if (now - next > period) next = now;  // far behind: resynchronise instead of bursting
      }
      serve_until(next, stop, false);
      if (stop.load(std::memory_order_relaxed)) break;
      if (reset_pending_) {
        apply_reset();
      } else if (have_command_ && Clock::now() - command_received_ <= command_timeout) {
        advance(command_velocity_, true);
      } else {
        ++counters_.command_timeouts;
        advance({0.0, 0.0}, false);
      }
    }
    publish_state();
    progress(Clock::now());
  }
  counters_.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return counters_;
}

std::string SimNode::summary() const {
  const SimNodeCounters& c = counters_;
  const std::int64_t iterations = c.steps + c.resets;
  char buf[768];
  std::snprintf(
      buf, sizeof buf,
      "ilogmr-sim: %lld steps (%lld resets, %lld out of reach) in %.3f s wall = %.0f steps/s, sim time %.3f s; "
      "published %lld (failures %lld); commands applied %lld, held still %lld (timeouts), "
      "lockstep timeouts %lld, overruns %lld, clamped steps %lld; rejected %lld "
      "(command decode %lld, command NaN/Inf %lld, stale %lld, reset decode %lld, reset NaN/Inf %lld)",
      static_cast<long long>(iterations), static_cast<long long>(c.resets), static_cast<long long>(c.resets_clamped),
      c.wall_s, c.wall_s > 0 ? static_cast<double>(iterations) / c.wall_s : 0.0, static_cast<double>(sim_ticks_) * dt_,
      static_cast<long long>(c.published), static_cast<long long>(c.publish_failures),
      static_cast<long long>(c.commands_applied), static_cast<long long>(c.command_timeouts),
      static_cast<long long>(c.lockstep_timeouts), static_cast<long long>(c.overruns),
      static_cast<long long>(c.clamped_steps), static_cast<long long>(c.rejected()),
      static_cast<long long>(c.bad_command_decode), static_cast<long long>(c.bad_command_value),
      static_cast<long long>(c.stale_commands), static_cast<long long>(c.bad_reset_decode),
      static_cast<long long>(c.bad_reset_value));
  return buf;
}

}  // namespace ilogmr::sim
