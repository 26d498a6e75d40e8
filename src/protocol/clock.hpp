// The wall clock of the messages: every utime field of the lcmtypes is in these units.
#pragma once

#include <chrono>
#include <cstdint>

namespace ilogmr {

//! [us] Wall-clock (CLOCK_REALTIME) time since the Unix epoch: a message's utime. Never allocates.
inline std::int64_t wall_utime() {
  using std::chrono::duration_cast;
  using std::chrono::microseconds;
  return duration_cast<microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace ilogmr
