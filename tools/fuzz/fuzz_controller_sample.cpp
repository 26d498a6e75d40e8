// Fuzz target: the controller's admission of demonstration samples on ILOGMR_SAMPLE: the same
// decode_exact + check_sample_values its callback runs before a sample reaches the learner.
// Invariants: decoding succeeds exactly for one whole demo_sample_t (size + fingerprint); an
// admitted sample has demo_id >= 0, 0 <= index < count <= the per-demonstration cap, and
// finite values below kMaxAbsValue; a refused one breaks one of those.
#include <cmath>
#include <cstdint>

#include "controller/state_gate.hpp"
#include "fuzz_check.hpp"
#include "protocol/lcm_codec.hpp"

using ilogmr::demo_sample_t;
using ilogmr::controller::Rejection;

namespace {

constexpr std::int32_t kMaxPerDemo = 1 << 17;  // the daemon's default max_samples_per_demo

bool is_whole(const std::uint8_t* data, std::size_t size) {
  static const demo_sample_t proto{};
  if (size != static_cast<std::size_t>(proto.getEncodedSize())) return false;
  const auto hash = static_cast<std::uint64_t>(demo_sample_t::getHash());
  for (int i = 0; i < 8; ++i) {
    if (data[i] != static_cast<std::uint8_t>(hash >> (56 - 8 * i))) return false;
  }
  return true;
}

bool ok(double v) { return std::isfinite(v) && std::fabs(v) <= ilogmr::controller::kMaxAbsValue; }

bool plausible(const demo_sample_t& s, std::int32_t cap) {
  if (s.demo_id < 0 || s.count < 1 || s.count > cap || s.index < 0 || s.index >= s.count) return false;
  for (double v : s.state)
    if (!ok(v)) return false;
  for (double v : s.velocity)
    if (!ok(v)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte picks the cap (the default, or a small one the fuzzer can reach).
  std::int32_t cap = kMaxPerDemo;
  if (size > 0) {
    cap = (data[0] & 1) != 0 ? 1 + data[0] : kMaxPerDemo;
    ++data;
    --size;
  }
  demo_sample_t s{};
  const bool decoded = ilogmr::decode_exact(size > 0 ? data : nullptr, static_cast<std::int64_t>(size), s);
  FUZZ_CHECK(decoded == (size > 0 && is_whole(data, size)), "decode verdict differs from size + fingerprint");
  if (!decoded) return 0;
  const Rejection rej = ilogmr::controller::check_sample_values(s, cap);
  FUZZ_CHECK((rej == Rejection::kNone) == plausible(s, cap), "check_sample_values disagrees with the contract");
  FUZZ_CHECK(rej == Rejection::kNone || rej == Rejection::kSize || rej == Rejection::kNonFinite, "unexpected reason");
  return 0;
}
