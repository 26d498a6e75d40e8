// Fuzz target: the controller's admission of arm states (controller/state_gate.hpp), the exact
// function its ILOGMR_STATE callback calls (StateGate::admit_bytes). Input: records (see
// fuzz_records.hpp); a record's payload is the datagram, its tag the milliseconds that pass
// before it arrives. Invariants:
//  - decoding succeeds exactly when the datagram is one whole arm_state_t: the encoded size and
//    the type's fingerprint (an oracle independent of the generated decoder);
//  - an admitted state is plausible: finite positions and velocities below kMaxAbsValue,
//    1 <= num_joints <= 3 with finite joints in use, seq >= 0;
//  - admitted states continue their stream (seq and utime increase, utime >= 0, no leap beyond
//    protocol::kMaxSeqStep / kMaxClockStepUs), except after a silence longer than the resync
//    timeout (a restarted source) or when a refused leap is continued by its successor, both
//    counted as resyncs; a negative clock is never admitted; last_seq() follows the admitted state;
//  - a refused state changes nothing (last_seq, resync count).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "controller/state_gate.hpp"
#include "fuzz_check.hpp"
#include "fuzz_records.hpp"

using ilogmr::arm_state_t;
using ilogmr::controller::Rejection;

namespace {

constexpr std::int64_t kResyncUs = 30'000;  // the daemon's: 3 periods at 100 Hz

bool is_whole_state(const std::uint8_t* data, std::size_t size) {
  static const arm_state_t proto{};
  static const auto kSize = static_cast<std::size_t>(proto.getEncodedSize());
  if (size != kSize) return false;
  const auto hash = static_cast<std::uint64_t>(arm_state_t::getHash());
  for (int i = 0; i < 8; ++i) {
    if (data[i] != static_cast<std::uint8_t>(hash >> (56 - 8 * i))) return false;
  }
  return true;
}

// The stream rule, written out independently of protocol::stream_order.
bool continues(std::int64_t last_seq, std::int64_t last_utime, const arm_state_t& s) {
  if (s.seq <= last_seq || s.utime <= last_utime) return false;
  // Exact differences (both positive here) in 64 unsigned bits.
  const std::uint64_t dseq = static_cast<std::uint64_t>(s.seq) - static_cast<std::uint64_t>(last_seq);
  const std::uint64_t dt = static_cast<std::uint64_t>(s.utime) - static_cast<std::uint64_t>(last_utime);
  return dseq <= 1'000'000 && dt <= 3'600'000'000ULL;
}

bool ok(double v) { return std::isfinite(v) && std::fabs(v) <= ilogmr::controller::kMaxAbsValue; }

bool plausible(const arm_state_t& s) {
  if (s.num_joints < 1 || s.num_joints > 3 || s.seq < 0) return false;
  for (int i = 0; i < 2; ++i) {
    if (!ok(s.hand[i]) || !ok(s.hand_velocity[i]) || !ok(s.start[i]) || !ok(s.object[i])) return false;
  }
  for (int j = 0; j < s.num_joints; ++j) {
    if (!std::isfinite(s.joint_angle[j]) || !std::isfinite(s.joint_velocity[j])) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ilogmr::controller::StateGate gate(kResyncUs);
  ilogmr::fuzz::RecordReader in(data, size);
  ilogmr::fuzz::Record r;
  std::int64_t now = 1'000'000;
  std::int64_t last_seq = -1;
  std::int64_t last_utime = -1;
  std::int64_t last_accept = 0;
  while (in.next(r)) {
    now += static_cast<std::int64_t>(r.tag) * 1000;
    const std::int64_t seq_before = gate.last_seq();
    const std::int64_t resyncs_before = gate.resyncs();
    arm_state_t s{};
    const Rejection rej = gate.admit_bytes(r.size > 0 ? r.data : nullptr, static_cast<std::int64_t>(r.size), now, s);
    const bool whole = r.size > 0 && is_whole_state(r.data, r.size);
    FUZZ_CHECK((rej == Rejection::kDecode) == !whole, "decode verdict differs from size + fingerprint");
    FUZZ_CHECK(static_cast<int>(rej) >= 0 && rej < Rejection::kCount_, "rejection out of range");
    if (rej != Rejection::kNone) {
      FUZZ_CHECK(gate.last_seq() == seq_before && gate.resyncs() == resyncs_before, "a refused state changed the gate");
      if (rej == Rejection::kRepeated) FUZZ_CHECK(s.seq == seq_before, "repeated but a different seq");
      if (rej == Rejection::kOutOfOrder) {
        FUZZ_CHECK(s.utime < 0 || (last_seq >= 0 && !continues(last_seq, last_utime, s)),
                   "out of order but it continues the stream");
      }
      if (rej == Rejection::kNonFinite || rej == Rejection::kSize)
        FUZZ_CHECK(!plausible(s), "a plausible state refused");
      continue;
    }
    FUZZ_CHECK(plausible(s), "an implausible state was admitted");
    FUZZ_CHECK(gate.last_seq() == s.seq, "last_seq does not follow the admitted state");
    FUZZ_CHECK(s.utime >= 0, "a negative clock was admitted");
    if (last_seq >= 0 && !continues(last_seq, last_utime, s)) {
      FUZZ_CHECK(s.seq != last_seq, "a repeated seq was admitted");
      // Within the resync timeout only a leap's successor may switch the stream: it is newer.
      FUZZ_CHECK(now - last_accept > kResyncUs || s.seq > last_seq,
                 "an older seq was admitted within the resync timeout");
      FUZZ_CHECK(gate.resyncs() == resyncs_before + 1, "a resync was not counted");
    } else {
      FUZZ_CHECK(gate.resyncs() == resyncs_before, "a resync counted for a state that continues the stream");
    }
    last_seq = s.seq;
    last_utime = s.utime;
    last_accept = now;
  }
  return 0;
}
