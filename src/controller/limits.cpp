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

LimitReport apply_limits_nd(const Limits& limits, int dim, const double* point, double* v) {
  if (dim != 3) return apply_limits(limits, point, v);
  LimitReport report;
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(point[i]) && std::isfinite(v[i]);
  if (!finite) {
    for (int i = 0; i < 3; ++i) v[i] = 0.0;
    report.nonfinite = true;
    return report;
  }
  const double dt = limits.lookahead_s;
  for (std::size_t i = 0; i < 3; ++i) {
    const double room = v[i] > 0.0 ? std::max(0.0, limits.workspace3_max[i] - point[i])   // [m]
                                   : std::max(0.0, point[i] - limits.workspace3_min[i]);  // [m]
    if (v[i] != 0.0 && std::fabs(v[i]) * dt > room) {
      v[i] = std::copysign(room / dt, v[i]);
      report.workspace = true;
    }
  }
  const double speed = std::hypot(v[0], v[1], v[2]);
  if (speed > limits.max_speed) {
    const double scale = limits.max_speed / speed;
    for (int i = 0; i < 3; ++i) v[i] *= scale;
    report.speed = true;
  }
  return report;
}

}  // namespace ilogmr::controller
