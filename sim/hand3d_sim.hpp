// The 3-D kinematic hand of ilogmr-sim3d: a point that follows velocity commands with a speed limit
// inside a box, plus its start and one object. No dynamics: x += clamp(v) * dt.
#pragma once

#include <array>
#include <cstdint>

#include "protocol/scene3d.hpp"

namespace ilogmr::sim {

using Vec3 = std::array<double, 3>;

//! State of the simulated hand and its scene.
struct Hand3dState {
  Vec3 hand{0.0, 0.0, 0.6};    //!< [m]
  Vec3 velocity{};             //!< [m/s] applied in the last step
  Vec3 start{0.0, 0.0, 0.6};   //!< [m]
  Vec3 object{0.3, 0.3, 0.1};  //!< [m]
};

class Hand3dSim {
 public:
  //! dt [s] step, max_speed [m/s] speed limit; the hand stays in the box [box_min, box_max]
  //! (default: scene3d's workspace).
  Hand3dSim(double dt, double max_speed, const Vec3& box_min = scene3d::kWorkspaceMin,
            const Vec3& box_max = scene3d::kWorkspaceMax)
      : dt_(dt), max_speed_(max_speed), box_min_(box_min), box_max_(box_max) {}
  //! The hand to `start`, zero velocity, the object placed.
  void reset(const Vec3& start, const Vec3& object);
  //! One step with the commanded velocity (scaled down to the speed limit; non-finite: zero).
  //! True if it was clamped by the speed limit or the box.
  bool step(const Vec3& command);
  const Hand3dState& state() const { return s_; }
  double dt() const { return dt_; }  //!< [s]

 private:
  double dt_;
  double max_speed_;
  Vec3 box_min_, box_max_;
  Hand3dState s_;
};

}  // namespace ilogmr::sim
