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
//! Offset of each region's square centre from kCenter (x and y for the corners, y for the middle
//! regions), and its half-size.
inline constexpr double kCornerOffset = 0.30;
inline constexpr double kRegionHalf = 0.06;
//! Half-size of the square around kCenter in which "outside" starts are drawn (outside
//! the start square, inside this one).
inline constexpr double kOutsideHalf = 0.18;
//! Largest factor by which the squares above may be scaled (teacher and experiment
//! --start-scale / --object-scale): at 3 they all stay inside the workspace box below. Object
//! squares scaled above 2.5 overlap their neighbours (0.3 m apart); an object there belongs to the
//! task of the nearest centre (region_of), so the evaluation may credit the other task.
inline constexpr double kMaxSceneScale = 3.0;

//! Tasks are selected by the object's region only (never labelled on the wire): the four corners
//! of the paper and two middle regions, above and below the start square.
enum class Region : int {
  kUpperLeft = 1,
  kUpperRight = 2,
  kLowerLeft = 3,
  kLowerRight = 4,
  kUpperMiddle = 5,
  kLowerMiddle = 6,
};
//! Regions (tasks) 1..kNumRegions.
inline constexpr int kNumRegions = 6;

//! Centre of a region's square.
inline constexpr Vec2 region_center(Region c) {
  switch (c) {
    case Region::kUpperMiddle: return {kCenter[0], kCenter[1] + kCornerOffset};
    case Region::kLowerMiddle: return {kCenter[0], kCenter[1] - kCornerOffset};
    default: break;
  }
  const double sx = (c == Region::kUpperLeft || c == Region::kLowerLeft) ? -1.0 : 1.0;
  const double sy = (c == Region::kUpperLeft || c == Region::kUpperRight) ? 1.0 : -1.0;
  return {kCenter[0] + sx * kCornerOffset, kCenter[1] + sy * kCornerOffset};
}

//! Region whose square centre is nearest to an object position (evaluation only).
inline Region region_of(const Vec2& object) {
  Region best = Region::kUpperLeft;
  double best_d2 = 1e300;
  for (int r = 1; r <= kNumRegions; ++r) {
    const Vec2 c = region_center(static_cast<Region>(r));
    const double d2 = (object[0] - c[0]) * (object[0] - c[0]) + (object[1] - c[1]) * (object[1] - c[1]);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<Region>(r);
    }
  }
  return best;
}

//! Arm: three links from the base at the origin [m]; total reach 1.35 m.
inline constexpr std::array<double, 3> kLinkLengths{0.55, 0.45, 0.35};
//! Hand speed limit enforced by the controller [m/s] and the workspace box it keeps the hand in.
inline constexpr double kMaxHandSpeed = 0.6;
inline constexpr Vec2 kWorkspaceMin{-0.75, 0.15};
inline constexpr Vec2 kWorkspaceMax{0.75, 1.30};

}  // namespace ilogmr::scene
