// Geometry helpers shared by the teacher's path tests (teacher_tasks_test, teacher_style_b_test).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "teacher/tasks.hpp"

namespace ilogmr::teacher::test {

inline constexpr double kPi = 3.14159265358979323846;

//! Unwrapped angle of each position around `c` [rad].
inline std::vector<double> unwrapped_angles(const std::vector<Vec2>& pos, const Vec2& c) {
  std::vector<double> out;
  for (const Vec2& p : pos) {
    double a = std::atan2(p[1] - c[1], p[0] - c[0]);
    if (!out.empty()) {
      while (a - out.back() > kPi) a -= 2 * kPi;
      while (a - out.back() < -kPi) a += 2 * kPi;
    }
    out.push_back(a);
  }
  return out;
}

//! Bounding box of pos[k0..k1] and its distances from c [m].
struct Extent {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, rmin = 1e9, rmax = 0.0;
};
inline Extent extent_of(const std::vector<Vec2>& pos, std::size_t k0, std::size_t k1, const Vec2& c) {
  Extent e;
  for (std::size_t k = k0; k <= k1 && k < pos.size(); ++k) {
    e.xmin = std::min(e.xmin, pos[k][0]);
    e.xmax = std::max(e.xmax, pos[k][0]);
    e.ymin = std::min(e.ymin, pos[k][1]);
    e.ymax = std::max(e.ymax, pos[k][1]);
    const double r = std::hypot(pos[k][0] - c[0], pos[k][1] - c[1]);
    e.rmin = std::min(e.rmin, r);
    e.rmax = std::max(e.rmax, r);
  }
  return e;
}

//! A scene of one demonstration.
struct Scene {
  Vec2 start, object;
};

}  // namespace ilogmr::teacher::test
