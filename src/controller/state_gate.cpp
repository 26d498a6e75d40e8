#include "controller/state_gate.hpp"

#include <cmath>

#include "protocol/lcm_codec.hpp"

namespace ilogmr::controller {

namespace {

bool plausible(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i]) || std::fabs(v[i]) > kMaxAbsValue) return false;
  }
  return true;
}

}  // namespace

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kDecode: return "decode";
    case Rejection::kNonFinite: return "nonfinite";
    case Rejection::kSize: return "size";
    case Rejection::kOutOfOrder: return "out_of_order";
    case Rejection::kRepeated: return "repeated";
    case Rejection::kCount_: break;
  }
  return "unknown";
}

Rejection check_state_values(const arm_state_t& s) {
  if (s.num_joints < 1 || s.num_joints > kMaxJoints) return Rejection::kSize;
  if (s.seq < 0) return Rejection::kSize;
  if (!plausible(s.hand, 2) || !plausible(s.hand_velocity, 2) || !plausible(s.start, 2) || !plausible(s.object, 2)) {
    return Rejection::kNonFinite;
  }
  // Only the joints in use must be valid; unused slots may hold anything finite or not.
  for (int j = 0; j < s.num_joints; ++j) {
    if (!std::isfinite(s.joint_angle[j]) || !std::isfinite(s.joint_velocity[j])) return Rejection::kNonFinite;
  }
  return Rejection::kNone;
}

Rejection check_sample_values(const demo_sample_t& s, std::int32_t max_samples_per_demo) {
  if (s.demo_id < 0 || s.count < 1 || s.count > max_samples_per_demo || s.index < 0 || s.index >= s.count) {
    return Rejection::kSize;
  }
  if (!plausible(s.state, 8) || !plausible(s.velocity, 2)) return Rejection::kNonFinite;
  return Rejection::kNone;
}

Rejection StateGate::admit_bytes(const void* data, std::int64_t size, std::int64_t now_us, arm_state_t& out) {
  if (!decode_exact(data, size, out)) return Rejection::kDecode;
  return admit(out, now_us);
}

Rejection check_task_state_values(const task_state_t& s, int dim, int num_points) {
  if (s.dim != dim || s.num_points != num_points || s.seq < 0) return Rejection::kSize;
  for (int i = 0; i < num_points; ++i)
    if (!s.valid[i]) return Rejection::kSize;
  if (!plausible(s.position, dim * num_points)) return Rejection::kNonFinite;
  return Rejection::kNone;
}

Rejection check_task_sample_values(const task_sample_t& s, int dim, int num_points, std::int32_t max_samples_per_demo) {
  if (s.dim != dim || s.num_points != num_points) return Rejection::kSize;
  if (s.demo_id < 0 || s.count < 1 || s.count > max_samples_per_demo || s.index < 0 || s.index >= s.count) {
    return Rejection::kSize;
  }
  if (!plausible(s.position, dim * num_points) || !plausible(s.velocity, dim)) return Rejection::kNonFinite;
  return Rejection::kNone;
}

Rejection StateGate::admit(const arm_state_t& s, std::int64_t now_us) {
  const Rejection r = check_state_values(s);
  if (r != Rejection::kNone) return r;
  return admit_order(s.seq, s.utime, now_us);
}

Rejection StateGate::admit(const task_state_t& s, int dim, int num_points, std::int64_t now_us) {
  const Rejection r = check_task_state_values(s, dim, num_points);
  if (r != Rejection::kNone) return r;
  return admit_order(s.seq, s.utime, now_us);
}

Rejection StateGate::admit_order(std::int64_t seq, std::int64_t utime, std::int64_t now_us) {
  if (utime < 0) return Rejection::kOutOfOrder;  // the stream rule, also for a first state
  if (have_newest_) {
    const protocol::Order order = protocol::stream_order(newest_, seq, utime);
    if (order == protocol::Order::kRepeated) return Rejection::kRepeated;
    if (order != protocol::Order::kNext) {
      const bool silence = now_us - last_accept_us_ > resync_timeout_us_;
      const bool confirms_leap =
          have_candidate_ && protocol::stream_order(candidate_, seq, utime) == protocol::Order::kNext;
      if (!silence && !confirms_leap) {
        if (order == protocol::Order::kJump) {
          candidate_ = {seq, utime};
          have_candidate_ = true;
          ++jumps_;
        }
        return Rejection::kOutOfOrder;
      }
      ++resyncs_;  // the source restarted (or renumbered): follow the new stream
    }
  }
  newest_ = {seq, utime};
  have_newest_ = true;
  have_candidate_ = false;  // the stream the state continues is alive: a leap before it was none
  last_accept_us_ = now_us;
  return Rejection::kNone;
}

}  // namespace ilogmr::controller
