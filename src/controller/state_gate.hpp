// Admission of incoming messages (decode, value checks, sequence ordering) and the state
// watchdog. Every refused message gets exactly one Rejection reason, counted in the status.
#pragma once

#include <array>
#include <cstdint>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "ilogmr/task_sample_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/stream_order.hpp"

namespace ilogmr::controller {

//! Why a message was refused (one reason per message). Indexes RejectionCounts.
enum class Rejection : int {
  kNone = 0,    //!< accepted
  kDecode,      //!< did not decode, or decoded from fewer/more bytes than received
  kNonFinite,   //!< NaN, Inf, or a magnitude beyond kMaxAbsValue
  kSize,        //!< array size or count out of range (num_joints, sample index/count, mode)
  kOutOfOrder,  //!< state out of its stream's order: older seq, clock back or negative, a leap
  kRepeated,    //!< state whose sequence number was already accepted
  kCount_,      //!< number of values (not a reason)
};
//! Short name of a reason ("decode", "nonfinite", ...).
const char* to_string(Rejection r);

//! Per-reason counters, indexed by Rejection.
using RejectionCounts = std::array<std::int64_t, static_cast<int>(Rejection::kCount_)>;

//! [m or m/s] largest magnitude accepted in any state or sample field; beyond it the value is
//! treated like a non-finite one (no arm of this system reaches a kilometre).
inline constexpr double kMaxAbsValue = 1.0e3;
//! [-] most joints an arm_state_t may report (its arrays hold 3).
inline constexpr int kMaxJoints = 3;

//! Value checks of a decoded state, no ordering: finite and plausible positions and velocities,
//! 1 <= num_joints <= 3 with finite joint values, seq >= 0.
Rejection check_state_values(const arm_state_t& s);

//! Value checks of a decoded demonstration sample: finite state and velocity, demo_id >= 0,
//! 0 <= index < count <= max_samples_per_demo.
Rejection check_sample_values(const demo_sample_t& s, std::int32_t max_samples_per_demo);

//! Value checks of a decoded task_state_t for a space of `dim` coordinates and `num_points` points:
//! dim and num_points equal to the space's and every point marked valid (else kSize), seq >= 0
//! (kSize), the points' coordinates finite and plausible (kNonFinite; unused entries ignored).
Rejection check_task_state_values(const task_state_t& s, int dim, int num_points);

//! Value checks of a decoded task_sample_t for such a space: dim and num_points (kSize), demo_id,
//! index and count as check_sample_values, finite and plausible points and velocity (kNonFinite).
Rejection check_task_sample_values(const task_sample_t& s, int dim, int num_points, std::int32_t max_samples_per_demo);

//! Admits arm states in stream order (protocol/stream_order.hpp, the rule the recorder applies
//! too): a state is accepted if its values are valid and it continues the stream of the newest
//! accepted one (seq and utime increase, utime >= 0, no leap beyond protocol::kMaxSeqStep or
//! kMaxClockStepUs). Refusals of order are counted as kOutOfOrder (kRepeated for an equal seq).
//!
//! Restarts. A source that restarts with its seq (and clock) going back is followed only after
//! nothing was accepted for resync_timeout_us: the controller goes stale first, then follows the
//! new stream (a step back is also what a reordered datagram looks like, so it never switches
//! the stream by itself). A leap forward (a source renumbered, or one forged datagram with a seq
//! of 2^62) is not a reason to refuse the real stream afterwards: the leaping state is refused
//! and kept as a candidate; the stream switches to it only when the next admitted state
//! continues the candidate rather than the current stream (or after the silence, as above).
//! Not thread-safe: owned by the thread that decodes states.
class StateGate {
 public:
  //! resync_timeout_us [us]: silence after which a stream that went back (or leapt) is followed.
  explicit StateGate(std::int64_t resync_timeout_us) : resync_timeout_us_(resync_timeout_us) {}

  //! Decodes bytes (decode_exact) into out and admits it. now_us [us] is a monotonic clock.
  Rejection admit_bytes(const void* data, std::int64_t size, std::int64_t now_us, arm_state_t& out);
  //! Admits a decoded state. now_us [us] is a monotonic clock.
  Rejection admit(const arm_state_t& s, std::int64_t now_us);
  //! Admits a decoded task_state_t of a space of `dim` and `num_points` by the same stream rule.
  Rejection admit(const task_state_t& s, int dim, int num_points, std::int64_t now_us);

  //! Sequence number of the newest accepted state (-1 before the first).
  std::int64_t last_seq() const { return have_newest_ ? newest_.seq : -1; }
  //! Times the gate switched to a new stream: a restarted source after the resync timeout, or a
  //! leap confirmed by its successor.
  std::int64_t resyncs() const { return resyncs_; }
  //! States refused because their seq or clock leapt forward (each also counted kOutOfOrder).
  std::int64_t jumps() const { return jumps_; }

 private:
  Rejection admit_order(std::int64_t seq, std::int64_t utime, std::int64_t now_us);

  std::int64_t resync_timeout_us_;
  protocol::StreamPoint newest_{};
  bool have_newest_ = false;
  protocol::StreamPoint candidate_{};  // the newest refused leap
  bool have_candidate_ = false;
  std::int64_t last_accept_us_ = 0;
  std::int64_t resyncs_ = 0;
  std::int64_t jumps_ = 0;
};

//! Watchdog over the arrival times of accepted states: stale when none arrived within the
//! timeout (and before the first). Plain value type; one thread at a time.
class Watchdog {
 public:
  //! timeout_us [us]: maximum age of the newest accepted state.
  explicit Watchdog(std::int64_t timeout_us) : timeout_us_(timeout_us) {}
  //! Records an accepted state's arrival at arrival_us [us].
  void feed(std::int64_t arrival_us) {
    last_us_ = arrival_us;
    fed_ = true;
  }
  //! True when no state arrived within the timeout before now_us [us].
  bool stale(std::int64_t now_us) const { return !fed_ || now_us - last_us_ > timeout_us_; }
  //! [us] the timeout.
  std::int64_t timeout_us() const { return timeout_us_; }
  //! [us] arrival time of the newest accepted state (0 before the first).
  std::int64_t last_arrival_us() const { return last_us_; }

 private:
  std::int64_t timeout_us_;
  std::int64_t last_us_ = 0;
  bool fed_ = false;
};

}  // namespace ilogmr::controller
