// Admission of incoming messages (decode, value checks, sequence ordering) and the state
// watchdog. Every refused message gets exactly one Rejection reason, counted in the status.
#pragma once

#include <array>
#include <cstdint>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/demo_sample_t.hpp"

namespace ilogmr::controller {

//! Why a message was refused (one reason per message). Indexes RejectionCounts.
enum class Rejection : int {
  kNone = 0,    //!< accepted
  kDecode,      //!< did not decode, or decoded from fewer/more bytes than received
  kNonFinite,   //!< NaN, Inf, or a magnitude beyond kMaxAbsValue
  kSize,        //!< array size or count out of range (num_joints, sample index/count, mode)
  kOutOfOrder,  //!< state older than the newest accepted one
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

//! Admits arm states in sequence order. A state is accepted if its values are valid and its seq
//! is newer than every accepted one. A source that restarts (seq going back) is re-admitted only
//! after nothing was accepted for resync_timeout_us: the controller goes stale first, then
//! follows the new stream. Not thread-safe: owned by the thread that decodes states.
class StateGate {
 public:
  //! resync_timeout_us [us]: silence after which any seq is admitted again.
  explicit StateGate(std::int64_t resync_timeout_us) : resync_timeout_us_(resync_timeout_us) {}

  //! Decodes bytes (decode_exact) into out and admits it. now_us [us] is a monotonic clock.
  Rejection admit_bytes(const void* data, std::int64_t size, std::int64_t now_us, arm_state_t& out);
  //! Admits a decoded state. now_us [us] is a monotonic clock.
  Rejection admit(const arm_state_t& s, std::int64_t now_us);

  //! Sequence number of the newest accepted state (-1 before the first).
  std::int64_t last_seq() const { return last_seq_; }
  //! Times a restarted source was re-admitted after the resync timeout.
  std::int64_t resyncs() const { return resyncs_; }

 private:
  std::int64_t resync_timeout_us_;
  std::int64_t last_seq_ = -1;
  std::int64_t last_accept_us_ = 0;
  std::int64_t resyncs_ = 0;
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
