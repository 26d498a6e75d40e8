// Geometry of the paper's experiment (section III), shared by the simulator, the teacher and
// the experiment. Robot frame: origin at the arm's base, x right, y up, metres.
#pragma once

#include <array>

namespace ilogmr::scene {

using Vec2 = std::array<double, 2>;

//! Centre of the "figure" the demonstrator draws in (the paper's Matlab window).
inline constexpr Vec2 kCenter{0.0, 0.75};
//! Half-size of the central square in which demonstrations start.
inline constexpr double kStartHalf = 0.08;
//! Offset of each corner square's centre from kCenter, and its half-size.
inline constexpr double kCornerOffset = 0.30;
inline constexpr double kCornerHalf = 0.06;
//! Half-size of the square around kCenter in which "outside" starts are drawn (outside
//! the start square, inside this one).
inline constexpr double kOutsideHalf = 0.18;
//! Largest factor by which the squares above may be scaled (teacher and experiment
//! --start-scale / --object-scale): at 3 they all stay inside the workspace box below.
inline constexpr double kMaxSceneScale = 3.0;

//! Tasks are selected by the object's corner only (never labelled on the wire).
enum class Corner : int { kUpperLeft = 1, kUpperRight = 2, kLowerLeft = 3, kLowerRight = 4 };

//! Centre of a corner square.
inline constexpr Vec2 corner_center(Corner c) {
  const double sx = (c == Corner::kUpperLeft || c == Corner::kLowerLeft) ? -1.0 : 1.0;
  const double sy = (c == Corner::kUpperLeft || c == Corner::kUpperRight) ? 1.0 : -1.0;
  return {kCenter[0] + sx * kCornerOffset, kCenter[1] + sy * kCornerOffset};
}

//! Corner whose square is nearest to an object position (evaluation only).
inline Corner corner_of(const Vec2& object) {
  const bool left = object[0] < kCenter[0];
  const bool up = object[1] >= kCenter[1];
  if (up) return left ? Corner::kUpperLeft : Corner::kUpperRight;
  return left ? Corner::kLowerLeft : Corner::kLowerRight;
}

//! Arm: three links from the base at the origin [m]; total reach 1.35 m.
inline constexpr std::array<double, 3> kLinkLengths{0.55, 0.45, 0.35};
//! Hand speed limit enforced by the controller [m/s] and the workspace box it keeps the hand in.
inline constexpr double kMaxHandSpeed = 0.6;
inline constexpr Vec2 kWorkspaceMin{-0.75, 0.15};
inline constexpr Vec2 kWorkspaceMax{0.75, 1.30};

}  // namespace ilogmr::scene
