#include "controller/limits.hpp"

#include <algorithm>
#include <cmath>

namespace ilogmr::controller {

LimitReport apply_limits(const Limits& limits, const double hand[2], double v[2]) {
  LimitReport report;
  if (!std::isfinite(hand[0]) || !std::isfinite(hand[1]) || !std::isfinite(v[0]) || !std::isfinite(v[1])) {
    v[0] = 0.0;
    v[1] = 0.0;
    report.nonfinite = true;
    return report;
  }
  const double dt = limits.lookahead_s;
  for (int i = 0; i < 2; ++i) {
    if (v[i] > 0.0) {
      const double room = std::max(0.0, limits.workspace_max[i] - hand[i]);  // [m]
      if (v[i] * dt > room) {
        v[i] = room / dt;
        report.workspace = true;
      }
    } else if (v[i] < 0.0) {
      const double room = std::max(0.0, hand[i] - limits.workspace_min[i]);  // [m]
      if (-v[i] * dt > room) {
        v[i] = -room / dt;
        report.workspace = true;
      }
    }
  }
  const double speed = std::hypot(v[0], v[1]);
  if (speed > limits.max_speed) {
    const double scale = limits.max_speed / speed;
    v[0] *= scale;
    v[1] *= scale;
    report.speed = true;
  }
  return report;
}

}  // namespace ilogmr::controller
