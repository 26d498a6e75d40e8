// Message admission and the watchdog (src/controller/state_gate.hpp).
#include "controller/state_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "controller_test_util.hpp"
#include "ilogmr/velocity_command_t.hpp"

namespace {

using ilogmr::controller::check_sample_values;
using ilogmr::controller::check_state_values;
using ilogmr::controller::Rejection;
using ilogmr::controller::StateGate;
using ilogmr::controller::Watchdog;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(StateValues, ValidStateAccepted) {
  EXPECT_EQ(check_state_values(ctltest::make_state(0, {0.1, 0.7})), Rejection::kNone);
}

TEST(StateValues, NonFiniteFieldsRejected) {
  for (int field = 0; field < 8; ++field) {
    for (double bad : {kNaN, kInf, -kInf, 1e9}) {
      auto s = ctltest::make_state(0, {0.1, 0.7});
      double* targets[8] = {&s.hand[0],  &s.hand[1],   &s.hand_velocity[0], &s.hand_velocity[1],
                            &s.start[0], &s.object[1], &s.joint_angle[0],   &s.joint_velocity[2]};
      *targets[field] = bad;
      if (field >= 6 && std::isfinite(bad)) continue;  // joints have no magnitude bound
      EXPECT_EQ(check_state_values(s), Rejection::kNonFinite) << "field " << field << " = " << bad;
    }
  }
}

TEST(StateValues, UnusedJointSlotsAreIgnored) {
  auto s = ctltest::make_state(0, {0.1, 0.7});
  s.num_joints = 2;
  s.joint_angle[2] = kNaN;
  EXPECT_EQ(check_state_values(s), Rejection::kNone);
  s.num_joints = 3;
  EXPECT_EQ(check_state_values(s), Rejection::kNonFinite);
}

TEST(StateValues, JointCountOutOfRangeRejected) {
  for (int n : {-1, 0, 4, 1000}) {
    auto s = ctltest::make_state(0, {0.1, 0.7});
    s.num_joints = n;
    EXPECT_EQ(check_state_values(s), Rejection::kSize) << n;
  }
  auto s = ctltest::make_state(0, {0.1, 0.7});
  s.seq = -5;
  EXPECT_EQ(check_state_values(s), Rejection::kSize);
}

TEST(SampleValues, RangesAndFiniteness) {
  ilogmr::demo_sample_t s{};
  s.demo_id = 3;
  s.index = 0;
  s.count = 10;
  EXPECT_EQ(check_sample_values(s, 100), Rejection::kNone);
  auto t = s;
  t.index = 10;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kSize);
  t = s;
  t.index = -1;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kSize);
  t = s;
  t.count = 101;
  t.index = 0;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kSize);
  t = s;
  t.demo_id = -1;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kSize);
  t = s;
  t.state[5] = kNaN;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kNonFinite);
  t = s;
  t.velocity[1] = -kInf;
  EXPECT_EQ(check_sample_values(t, 100), Rejection::kNonFinite);
}

TEST(StateGate, OrderingRepeatedAndOutOfOrder) {
  StateGate gate(30000);
  std::int64_t now = 1000000;
  EXPECT_EQ(gate.admit(ctltest::make_state(5, {0, 0.7}), now), Rejection::kNone);
  EXPECT_EQ(gate.admit(ctltest::make_state(5, {0, 0.7}), now + 1), Rejection::kRepeated);
  EXPECT_EQ(gate.admit(ctltest::make_state(4, {0, 0.7}), now + 2), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(ctltest::make_state(7, {0, 0.7}), now + 3), Rejection::kNone) << "gaps are fine";
  EXPECT_EQ(gate.admit(ctltest::make_state(6, {0, 0.7}), now + 4), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.last_seq(), 7);
  // An invalid state does not move the sequence.
  auto bad = ctltest::make_state(100, {kNaN, 0.7});
  EXPECT_EQ(gate.admit(bad, now + 5), Rejection::kNonFinite);
  EXPECT_EQ(gate.admit(ctltest::make_state(8, {0, 0.7}), now + 6), Rejection::kNone);
}

TEST(StateGate, RestartedSourceFollowedOnlyAfterSilence) {
  StateGate gate(30000);
  const std::int64_t t0 = 1000000;
  ASSERT_EQ(gate.admit(ctltest::make_state(500, {0, 0.7}), t0), Rejection::kNone);
  // The source restarts at seq 0: refused while the old stream is recent...
  EXPECT_EQ(gate.admit(ctltest::make_state(0, {0, 0.7}), t0 + 10000), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(ctltest::make_state(1, {0, 0.7}), t0 + 29000), Rejection::kOutOfOrder);
  // ... and followed once nothing was accepted for the resync timeout.
  EXPECT_EQ(gate.admit(ctltest::make_state(2, {0, 0.7}), t0 + 31000), Rejection::kNone);
  EXPECT_EQ(gate.resyncs(), 1);
  EXPECT_EQ(gate.admit(ctltest::make_state(3, {0, 0.7}), t0 + 32000), Rejection::kNone);
  // A repeat of the newest is never accepted, however late.
  EXPECT_EQ(gate.admit(ctltest::make_state(3, {0, 0.7}), t0 + 900000), Rejection::kRepeated);
}

// ctltest::make_state(seq) stamps utime = 1 s + seq * 10 ms; these set the clock explicitly.
ilogmr::arm_state_t at(std::int64_t seq, std::int64_t utime) {
  auto s = ctltest::make_state(0, {0, 0.7});
  s.seq = seq;
  s.utime = utime;
  return s;
}

TEST(StreamOrder, TheRuleOfBothTheControllerAndTheRecorder) {
  using ilogmr::protocol::Order;
  using ilogmr::protocol::stream_order;
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  const ilogmr::protocol::StreamPoint p{100, 5'000'000};
  EXPECT_EQ(stream_order(p, 101, 5'010'000), Order::kNext);
  EXPECT_EQ(stream_order(p, 100, 5'010'000), Order::kRepeated);
  EXPECT_EQ(stream_order(p, 99, 5'010'000), Order::kOlder);
  EXPECT_EQ(stream_order(p, 101, 5'000'000), Order::kClockBackwards) << "a clock that stands still";
  EXPECT_EQ(stream_order(p, 101, 4'990'000), Order::kClockBackwards);
  EXPECT_EQ(stream_order(p, 101, -1), Order::kNegativeClock);
  EXPECT_EQ(stream_order(p, 101, kMin), Order::kNegativeClock);
  EXPECT_EQ(stream_order(p, 100 + ilogmr::protocol::kMaxSeqStep, 5'010'000), Order::kNext);
  EXPECT_EQ(stream_order(p, 101 + ilogmr::protocol::kMaxSeqStep, 5'010'000), Order::kJump);
  EXPECT_EQ(stream_order(p, std::int64_t{1} << 62, 5'010'000), Order::kJump);
  EXPECT_EQ(stream_order(p, kMax, kMax), Order::kJump);
  EXPECT_EQ(stream_order(p, 101, 5'000'000 + ilogmr::protocol::kMaxClockStepUs), Order::kNext);
  EXPECT_EQ(stream_order(p, 101, 5'000'001 + ilogmr::protocol::kMaxClockStepUs), Order::kJump);
  EXPECT_EQ(stream_order(p, 101, kMax), Order::kJump);
  // Differences that overflow int64 are still exact.
  EXPECT_EQ(stream_order({kMin, 0}, kMax, 1), Order::kJump);
  EXPECT_EQ(stream_order({-5, 0}, -4, 1), Order::kNext);
  // An unknown clock (utime < 0 in the point): only the seq and the sign of the clock count.
  EXPECT_EQ(stream_order({100, -1}, 101, 0), Order::kNext);
  EXPECT_EQ(stream_order({100, -1}, 101, -7), Order::kNegativeClock);
}

TEST(StateGate, ClockThatGoesBackOrIsNegativeIsOutOfOrder) {
  StateGate gate(30000);
  const std::int64_t now = 1000000;
  EXPECT_EQ(gate.admit(at(0, -1), now), Rejection::kOutOfOrder) << "a negative clock, even first";
  EXPECT_EQ(gate.last_seq(), -1);
  ASSERT_EQ(gate.admit(at(10, 100000), now + 1), Rejection::kNone);
  EXPECT_EQ(gate.admit(at(11, 90000), now + 2), Rejection::kOutOfOrder) << "seq up, clock back";
  EXPECT_EQ(gate.admit(at(12, 100000), now + 3), Rejection::kOutOfOrder) << "seq up, clock still";
  EXPECT_EQ(gate.admit(at(13, std::numeric_limits<std::int64_t>::min()), now + 4), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.last_seq(), 10) << "nothing refused moved the stream";
  EXPECT_EQ(gate.admit(at(14, 110000), now + 5), Rejection::kNone);
  // After a silence a restarted source is followed, but never with a negative clock.
  EXPECT_EQ(gate.admit(at(0, -5), now + 900000), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(at(0, 0), now + 900001), Rejection::kNone);
  EXPECT_EQ(gate.resyncs(), 1);
  EXPECT_EQ(gate.jumps(), 0);
}

TEST(StateGate, ALeapIsRefusedAndTheRealStreamKeepsFlowing) {
  StateGate gate(30000);
  std::int64_t now = 1000000;
  for (std::int64_t k = 1000; k < 1010; ++k) ASSERT_EQ(gate.admit(at(k, k * 10000), now++), Rejection::kNone);
  // One forged state with a seq of 2^62 (and one with a clock 2 h ahead): refused, counted...
  EXPECT_EQ(gate.admit(at(std::int64_t{1} << 62, 1010 * 10000), now++), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(at(1010, 1010 * 10000 + 7'200'000'000), now++), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.jumps(), 2);
  // ... and the real stream's next states are accepted at once (no gap of refusals).
  for (std::int64_t k = 1010; k < 1020; ++k) EXPECT_EQ(gate.admit(at(k, k * 10000), now++), Rejection::kNone) << k;
  EXPECT_EQ(gate.last_seq(), 1019);
  EXPECT_EQ(gate.resyncs(), 0);
  // A leap continued by the real stream is forgotten: a later state after it switches nothing.
  EXPECT_EQ(gate.admit(at((std::int64_t{1} << 62) + 1, 1020 * 10000), now++), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(at(1020, 1020 * 10000), now++), Rejection::kNone);
  EXPECT_EQ(gate.admit(at((std::int64_t{1} << 62) + 2, 1021 * 10000), now++), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.last_seq(), 1020);
}

TEST(StateGate, ALeapContinuedByItsSuccessorIsANewStream) {
  // A source renumbered (restarted with seq from the epoch, say): its first state is refused as a
  // leap, its second continues the first, and the gate follows the new stream from there.
  StateGate gate(30000);
  std::int64_t now = 1000000;
  ASSERT_EQ(gate.admit(at(5, 50000), now++), Rejection::kNone);
  const std::int64_t base = 1'700'000'000'000'000;
  EXPECT_EQ(gate.admit(at(base, 60000), now++), Rejection::kOutOfOrder);
  EXPECT_EQ(gate.admit(at(base + 1, 70000), now++), Rejection::kNone);
  EXPECT_EQ(gate.resyncs(), 1);
  EXPECT_EQ(gate.jumps(), 1);
  EXPECT_EQ(gate.last_seq(), base + 1);
  EXPECT_EQ(gate.admit(at(6, 80000), now++), Rejection::kOutOfOrder) << "the old numbering is behind now";
  // After a silence, a leap is followed at once (as any restart).
  EXPECT_EQ(gate.admit(at(base + base, 90000), now + 100000), Rejection::kNone);
  EXPECT_EQ(gate.resyncs(), 2);
}

TEST(StateGate, BytesMustDecodeExactly) {
  StateGate gate(30000);
  ilogmr::arm_state_t out{};
  const auto good = ctltest::encode(ctltest::make_state(1, {0, 0.7}));
  EXPECT_EQ(gate.admit_bytes(good.data(), static_cast<std::int64_t>(good.size()), 1, out), Rejection::kNone);
  EXPECT_EQ(out.seq, 1);

  auto longer = ctltest::encode(ctltest::make_state(2, {0, 0.7}));
  longer.push_back(0);
  EXPECT_EQ(gate.admit_bytes(longer.data(), static_cast<std::int64_t>(longer.size()), 2, out), Rejection::kDecode);
  auto shorter = ctltest::encode(ctltest::make_state(3, {0, 0.7}));
  shorter.pop_back();
  EXPECT_EQ(gate.admit_bytes(shorter.data(), static_cast<std::int64_t>(shorter.size()), 3, out), Rejection::kDecode);
  std::vector<std::uint8_t> garbage(good.size(), 0xAB);
  EXPECT_EQ(gate.admit_bytes(garbage.data(), static_cast<std::int64_t>(garbage.size()), 4, out), Rejection::kDecode);
  EXPECT_EQ(gate.admit_bytes(nullptr, 0, 5, out), Rejection::kDecode);
  // Another message type on the state channel: its fingerprint differs.
  ilogmr::velocity_command_t cmd{};
  const auto other = ctltest::encode(cmd);
  EXPECT_EQ(gate.admit_bytes(other.data(), static_cast<std::int64_t>(other.size()), 6, out), Rejection::kDecode);
  EXPECT_EQ(gate.last_seq(), 1) << "nothing refused moved the sequence";
}

TEST(Watchdog, StaleBeforeFirstAndAfterTimeout) {
  Watchdog w(30000);
  EXPECT_TRUE(w.stale(0));
  w.feed(1000000);
  EXPECT_FALSE(w.stale(1000000));
  EXPECT_FALSE(w.stale(1030000));
  EXPECT_TRUE(w.stale(1030001));
  w.feed(1040000);
  EXPECT_FALSE(w.stale(1050000));
}

}  // namespace
