#include "sim/hand3d_sim.hpp"

#include <algorithm>
#include <cmath>

namespace ilogmr::sim {

void Hand3dSim::reset(const Vec3& start, const Vec3& object) {
  s_.start = start;
  s_.hand = start;
  s_.object = object;
  s_.velocity = {0.0, 0.0, 0.0};
}

bool Hand3dSim::step(const Vec3& command) {
  Vec3 v = command;
  bool clamped = false;
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
    v = {0.0, 0.0, 0.0};
    clamped = true;
  }
  const double speed = std::hypot(v[0], v[1], v[2]);
  if (speed > max_speed_) {
    for (double& c : v) c *= max_speed_ / speed;
    clamped = true;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const double next = s_.hand[i] + v[i] * dt_;
    const double held = std::clamp(next, box_min_[i], box_max_[i]);
    if (held != next) clamped = true;
    s_.velocity[i] = (held - s_.hand[i]) / dt_;
    s_.hand[i] = held;
  }
  return clamped;
}

}  // namespace ilogmr::sim
