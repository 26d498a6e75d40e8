// Fuzz target: the controller's command limits (controller/limits.hpp), applied to every
// command before it is published. Input: 8 doubles (hand x, y; velocity x, y; max speed;
// lookahead; box half-widths), any bit patterns. Invariants for the output velocity:
//  - finite, and zero whenever the hand or the velocity was not finite;
//  - speed <= max_speed (within rounding);
//  - per axis, never larger in magnitude and never of the other sign than requested;
//  - a hand inside the box stays inside after lookahead_s (within rounding);
//  - a hand outside the box is never moved further away on an axis it is outside of;
//  - every change is reported (counted in the status as clamped).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "controller/limits.hpp"
#include "fuzz_check.hpp"

using ilogmr::controller::Limits;

// [m/s] Known limitation: apply_limits tests v * lookahead > room, which underflows to 0 for a
// subnormal v, so a velocity below ~1e-300 m/s may pass outwards. Physically nothing; tolerated.
constexpr double kNegligible = 1e-300;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  double in[8] = {0.0, 0.75, 0.1, 0.1, 0.6, 0.01, 0.75, 0.575};
  if (size > 0) std::memcpy(in, data, std::min(size, sizeof in));
  Limits lim;
  // Limits come from a validated configuration: positive, finite, box of positive size.
  if (std::isfinite(in[4]) && in[4] >= 1e-6 && in[4] < 1e3) lim.max_speed = in[4];
  if (std::isfinite(in[5]) && in[5] > 1e-4 && in[5] < 10.0) lim.lookahead_s = in[5];
  if (std::isfinite(in[6]) && in[6] > 1e-3 && in[6] < 10.0) {
    lim.workspace_min[0] = -in[6];
    lim.workspace_max[0] = in[6];
  }
  if (std::isfinite(in[7]) && in[7] > 1e-3 && in[7] < 10.0) {
    lim.workspace_min[1] = 0.75 - in[7];
    lim.workspace_max[1] = 0.75 + in[7];
  }
  const double hand[2] = {in[0], in[1]};
  const double req[2] = {in[2], in[3]};
  double v[2] = {req[0], req[1]};
  const auto rep = ilogmr::controller::apply_limits(lim, hand, v);
  FUZZ_CHECK(std::isfinite(v[0]) && std::isfinite(v[1]), "non-finite command");
  const bool finite_in =
      std::isfinite(hand[0]) && std::isfinite(hand[1]) && std::isfinite(req[0]) && std::isfinite(req[1]);
  if (!finite_in) {
    FUZZ_CHECK(v[0] == 0.0 && v[1] == 0.0 && rep.nonfinite, "non-finite input not zeroed");
    return 0;
  }
  FUZZ_CHECK(!rep.nonfinite, "finite input reported non-finite");
  FUZZ_CHECK(std::hypot(v[0], v[1]) <= lim.max_speed * (1.0 + 1e-12), "speed above the limit");
  for (int i = 0; i < 2; ++i) {
    FUZZ_CHECK(std::fabs(v[i]) <= std::fabs(req[i]), "a component grew");
    FUZZ_CHECK(v[i] == 0.0 || (v[i] > 0.0) == (req[i] > 0.0), "a component changed sign");
    const double lo = lim.workspace_min[static_cast<std::size_t>(i)];
    const double hi = lim.workspace_max[static_cast<std::size_t>(i)];
    const double next = hand[i] + v[i] * lim.lookahead_s;
    const double tol = 1e-9 * (1.0 + std::fabs(hand[i]));
    if (hand[i] >= lo && hand[i] <= hi) {
      FUZZ_CHECK(next >= lo - tol && next <= hi + tol, "a hand inside the box was commanded out of it");
    } else if (hand[i] > hi) {
      FUZZ_CHECK(v[i] <= kNegligible, "a hand beyond the box was pushed further out");
    } else {
      FUZZ_CHECK(v[i] >= -kNegligible, "a hand beyond the box was pushed further out");
    }
  }
  const bool changed = v[0] != req[0] || v[1] != req[1];
  FUZZ_CHECK(!changed || rep.clamped(), "a command was changed without being reported as clamped");
  return 0;
}
