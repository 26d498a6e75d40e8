// Geometry of the 3-D example (task_spaces/hand3d.json, ilogmr-sim3d): a kinematic hand above
// a table, the robot's base at the origin, z up, metres. Shared by the simulator, the controller's
// default 3-D workspace box and the 3-D runner.
#pragma once

#include <array>

namespace ilogmr::scene3d {

using Vec3 = std::array<double, 3>;

//! The box the hand is kept in (the controller's default --workspace for a 3-D space).
inline constexpr Vec3 kWorkspaceMin{-1.0, -1.0, 0.0};
inline constexpr Vec3 kWorkspaceMax{1.0, 1.0, 1.5};
//! [m/s] the simulated hand's speed limit (the controller's --max-speed default is the arm's 0.5).
inline constexpr double kMaxHandSpeed = 0.5;

}  // namespace ilogmr::scene3d
