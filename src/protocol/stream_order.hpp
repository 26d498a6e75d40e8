// The order rule of an arm_state_t stream, one rule for every consumer of states (the
// controller's StateGate, the recorder): a state continues its stream when its seq and its
// utime (the source's clock, e.g. the simulator's) both increase, its clock is not negative, and
// neither leaps further than a source can plausibly have moved on between two states.
#pragma once

#include <cstdint>

namespace ilogmr::protocol {

//! [-] largest forward seq step that continues a stream (10^6: 2.8 h of lost states at 100 Hz).
//! A larger one is a source that restarted with another numbering, or a forged seq: never the
//! stream's new newest on its own say-so.
inline constexpr std::int64_t kMaxSeqStep = 1'000'000;
//! [us] largest forward clock step that continues a stream (one hour), for the same reason.
inline constexpr std::int64_t kMaxClockStepUs = 3'600'000'000;

//! Where a state stands relative to the newest accepted state of its stream.
enum class Order : int {
  kNext = 0,        //!< continues the stream: seq and utime increase, within the steps above
  kRepeated,        //!< seq equal to the newest
  kOlder,           //!< seq lower than the newest
  kClockBackwards,  //!< seq increases but utime does not (equal or lower)
  kNegativeClock,   //!< utime < 0: no source's clock reads before its start
  kJump,            //!< seq or utime leaps beyond kMaxSeqStep or kMaxClockStepUs
};

//! The newest accepted state of a stream: its seq and utime [us]. utime < 0: not known (the
//! clock is then not compared, only checked for a negative value).
struct StreamPoint {
  std::int64_t seq = 0;
  std::int64_t utime = -1;
};

namespace detail {
//! b - a for b > a, exact for any two int64 values (the difference fits in 64 unsigned bits).
inline std::uint64_t forward_distance(std::int64_t a, std::int64_t b) {
  return static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
}
}  // namespace detail

//! The rule: how a state (seq, utime [us]) relates to `newest`, the stream's newest accepted state.
inline Order stream_order(const StreamPoint& newest, std::int64_t seq, std::int64_t utime) {
  if (utime < 0) return Order::kNegativeClock;
  if (seq == newest.seq) return Order::kRepeated;
  if (seq < newest.seq) return Order::kOlder;
  if (detail::forward_distance(newest.seq, seq) > static_cast<std::uint64_t>(kMaxSeqStep)) return Order::kJump;
  if (newest.utime >= 0) {
    if (utime <= newest.utime) return Order::kClockBackwards;
    if (detail::forward_distance(newest.utime, utime) > static_cast<std::uint64_t>(kMaxClockStepUs)) {
      return Order::kJump;
    }
  }
  return Order::kNext;
}

}  // namespace ilogmr::protocol
