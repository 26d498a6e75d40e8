// Safety limits on the commanded hand velocity: a maximum speed and a workspace box the hand
// must stay in. Applied to every command before it is published; called from the control
// thread (no allocation, no syscall).
#pragma once

#include <array>

#include "protocol/scene.hpp"
#include "protocol/scene3d.hpp"

namespace ilogmr::controller {

//! The limits. Defaults are the experiment's (protocol/scene.hpp).
struct Limits {
  double max_speed = scene::kMaxHandSpeed;                     //!< [m/s] largest hand speed commanded
  std::array<double, 2> workspace_min = scene::kWorkspaceMin;  //!< [m] lower-left corner of the box
  std::array<double, 2> workspace_max = scene::kWorkspaceMax;  //!< [m] upper-right corner of the box
  //! [s] horizon over which a command must keep the hand in the box (the control period).
  double lookahead_s = 0.01;
  //! [m] the box of a 3-D task space (apply_limits_nd with dim 3; the 2-D box above otherwise).
  //! After lookahead_s, so that aggregate initialisations of the four fields above keep their meaning.
  std::array<double, 3> workspace3_min = scene3d::kWorkspaceMin;
  std::array<double, 3> workspace3_max = scene3d::kWorkspaceMax;  //!< [m]
};

//! What apply_limits() changed.
struct LimitReport {
  bool workspace = false;  //!< a component was reduced so the hand stays in the box
  bool speed = false;      //!< the velocity was scaled down to max_speed
  bool nonfinite = false;  //!< the velocity or hand was not finite: the command was zeroed
  //! Any change at all.
  bool clamped() const { return workspace || speed || nonfinite; }
};

//! Limits the velocity v [m/s] of a hand at `hand` [m], in place. Per axis, the component that
//! would carry the hand beyond the box within lookahead_s is reduced to reach the boundary at
//! most (zero when the hand is on or beyond it; motion back towards the box is always allowed).
//! Then the vector is scaled (direction kept) to at most max_speed, which keeps the box
//! constraint. A non-finite hand or velocity gives zero.
LimitReport apply_limits(const Limits& limits, const double hand[2], double v[2]);

//! apply_limits for a point of `dim` (2 or 3) coordinates: dim 2 is exactly apply_limits (the
//! 2-D box); dim 3 the same rule on the 3-D box workspace3_min/max, the speed by std::hypot of
//! three. Called from the control thread (no allocation).
LimitReport apply_limits_nd(const Limits& limits, int dim, const double* point, double* v);

}  // namespace ilogmr::controller
