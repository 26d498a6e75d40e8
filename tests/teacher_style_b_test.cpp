// Properties of the teacher's style B (tools/teacher/style_b.cpp), a second demonstrator of the six
// tasks: every path starts at the start, stays in the workspace, under the speed limit, starts
// moving at once and moves smoothly; each task keeps its meaning (1 reach ends at rest on the
// object, 2 S in the hand-start frame, 3 encircle ccw, 4 square around scene::kCenter ccw, 5 loop
// cw around the start heading up first, 6 around the object's right side ending at rest below it);
// and style B's details differ from style A's (the reach bulges to the other side, larger circles,
// a taller S, a squarer square).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "teacher/tasks.hpp"
#include "teacher_test_util.hpp"

using namespace ilogmr::teacher;
using ilogmr::scene::Region;
namespace scene = ilogmr::scene;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kSeeds = 60;

double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }
double norm_of(const Vec2& v) { return std::hypot(v[0], v[1]); }

TaskOptions style_b(double variability = 1.0) {
  TaskOptions o;
  o.style = Style::kB;
  o.variability = variability;
  return o;
}

using test::extent_of;
using test::Scene;
using test::unwrapped_angles;

Scene random_scene(Region r, Rng& rng) {
  Scene s;
  s.start = random_start(rng);
  s.object = random_object(r, rng);
  return s;
}

//! Index of the last sample still moving (paths that stop).
std::size_t moving_end(const RefPath& p) {
  std::size_t end = 0;
  for (std::size_t k = 0; k < p.vel.size(); ++k) {
    if (norm_of(p.vel[k]) > 1e-9) end = k;
  }
  return end;
}

//! What every style-B path has in common, whatever its task.
void check_common(const RefPath& p, Region r, const Scene& s, const std::string& what) {
  ASSERT_GE(p.pos.size(), 100u) << what;
  ASSERT_EQ(p.vel.size(), p.pos.size()) << what;
  EXPECT_EQ(p.region, r) << what;
  EXPECT_EQ(p.dt, 0.01) << what;
  EXPECT_EQ(p.pos.front(), s.start) << what << ": the path starts at the start";
  EXPECT_LE(p.max_speed(), 0.5 + 1e-9) << what;
  EXPECT_TRUE(inside_workspace(p, 0.02)) << what << ": leaves the workspace";
  // TaskOptions::onset 0.3: moving from the first sample, at about 0.3 x the cruise.
  EXPECT_GT(norm_of(p.vel.front()), 0.04) << what << ": starts moving at once";
  EXPECT_LT(norm_of(p.vel.front()), 0.16) << what << ": starts gently";
  for (std::size_t k = 0; k + 1 < p.pos.size(); ++k) {
    ASSERT_NEAR(p.pos[k][0] + p.vel[k][0] * p.dt, p.pos[k + 1][0], 1e-12) << what << " k " << k;
    ASSERT_NEAR(p.pos[k][1] + p.vel[k][1] * p.dt, p.pos[k + 1][1], 1e-12) << what << " k " << k;
  }
  double acc = 0.0;  // [m/s^2] a hand's accelerations
  for (std::size_t k = 0; k + 2 < p.vel.size(); ++k) acc = std::max(acc, dist(p.vel[k + 1], p.vel[k]) / p.dt);
  EXPECT_LT(acc, 3.0) << what;
  EXPECT_GT(p.duration(), 1.2) << what;
  EXPECT_LT(p.duration(), 8.5) << what;
  if (p.cyclic) {
    EXPECT_GT(norm_of(p.vel.back()), 0.1) << what << ": a cycle ends while moving";
    EXPECT_EQ(p.vel.back(), p.vel[p.vel.size() - 2]) << what << ": the last velocity continues the cycle";
    EXPECT_EQ(p.velocity_at(p.duration() + 1.0), p.vel.back()) << what;
  } else {
    EXPECT_EQ(norm_of(p.vel.back()), 0.0) << what;
    // At rest for 0.2-0.6 s at the end.
    const double hold = p.duration() - static_cast<double>(moving_end(p) + 1) * p.dt;
    EXPECT_GE(hold, 0.2 - 1e-9) << what;
    EXPECT_LE(hold, 0.6 + 1e-9) << what;
  }
}

//! Largest signed deviation from the start->object line over its length (> 0: to the left).
double signed_bulge(const RefPath& p, const Scene& s) {
  const double L = dist(s.start, s.object);
  double left = 0.0, right = 0.0;
  for (const Vec2& q : p.pos) {
    const double cross =
        (s.object[0] - s.start[0]) * (q[1] - s.start[1]) - (s.object[1] - s.start[1]) * (q[0] - s.start[0]);
    left = std::max(left, cross / (L * L));
    right = std::min(right, cross / (L * L));
  }
  return left > -right ? left : right;
}

//! First index one full counter-clockwise turn after k0 (ang.size() if none).
std::size_t one_turn_later(const std::vector<double>& ang, std::size_t k0) {
  std::size_t k1 = k0;
  while (k1 < ang.size() && ang[k1] < ang[k0] + 2 * kPi) ++k1;
  return k1;
}

//! Share of the samples [k0, k1) within 4 mm of their bounding box's edges (straight sides).
double straight_share(const std::vector<Vec2>& pos, std::size_t k0, std::size_t k1) {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (std::size_t k = k0; k < k1; ++k) {
    xmin = std::min(xmin, pos[k][0]);
    xmax = std::max(xmax, pos[k][0]);
    ymin = std::min(ymin, pos[k][1]);
    ymax = std::max(ymax, pos[k][1]);
  }
  std::size_t n = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    const double d = std::min({pos[k][0] - xmin, xmax - pos[k][0], pos[k][1] - ymin, ymax - pos[k][1]});
    if (d < 0.004) ++n;
  }
  return static_cast<double>(n) / static_cast<double>(k1 - k0);
}

}  // namespace

TEST(TeacherStyleB, Task1ReachEndsAtRestOnTheObjectBulgingRightWithATrapezoidProfile) {
  Rng rng(101);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperLeft, rng);
    Rng a_rng(static_cast<std::uint64_t>(i));
    const RefPath p = make_task_style_b(Region::kUpperLeft, s.start, s.object, rng, style_b());
    const RefPath a = make_task(Region::kUpperLeft, s.start, s.object, a_rng, TaskOptions{});
    const std::string what = "reach #" + std::to_string(i);
    check_common(p, Region::kUpperLeft, s, what);
    EXPECT_FALSE(p.cyclic) << what;
    EXPECT_LT(dist(p.pos.back(), s.object), 1e-9) << what << ": ends on the object";
    const std::size_t end = moving_end(p);
    for (std::size_t k = end + 1; k < p.pos.size(); ++k) EXPECT_EQ(p.pos[k], p.pos.back()) << what;
    // Bulges to the right of the way (clockwise side), style A to the left.
    const double bulge = signed_bulge(p, s);
    EXPECT_LT(bulge, -0.05) << what;
    EXPECT_GT(bulge, -0.14) << what;
    EXPECT_GT(signed_bulge(a, s), 0.0) << what << ": style A bulges left";
    // Trapezoid: a cruise at >= 90% of the peak for a good part of the motion, reached at a higher
    // acceleration than it is left at (a firmer start than stop).
    double peak = 0.0;
    for (std::size_t k = 0; k <= end; ++k) peak = std::max(peak, norm_of(p.vel[k]));
    std::size_t up = end, down = 0;
    for (std::size_t k = 0; k <= end; ++k) {
      if (norm_of(p.vel[k]) >= 0.9 * peak) {
        up = std::min(up, k);
        down = k;
      }
    }
    EXPECT_GT(peak, 0.2) << what;
    EXPECT_GT(down - up, end / 4) << what << ": a cruise";
    const double a_up = (0.9 * peak - norm_of(p.vel.front())) / (static_cast<double>(up) * p.dt);
    const double a_down = 0.9 * peak / (static_cast<double>(end - down) * p.dt);
    EXPECT_GT(a_up, 1.15 * a_down) << what << ": up at " << a_up << ", down at " << a_down << " m/s^2";
    EXPECT_LT(norm_of(p.vel[end]), 0.05) << what;
  }
}

TEST(TeacherStyleB, Task2SIsTheSameInTheHandStartFrameWhereverItStarts) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Vec2 starts[] = {{0.0, 0.75}, {0.08, 0.67}, {-0.08, 0.83}, {0.05, 0.70}};
    std::vector<RefPath> paths;
    for (const Vec2& st : starts) {
      Rng rng(seed);
      paths.push_back(make_task_style_b(Region::kUpperRight, st, {0.3, 1.05}, rng, style_b()));
    }
    for (std::size_t j = 1; j < paths.size(); ++j) {
      ASSERT_EQ(paths[j].pos.size(), paths[0].pos.size()) << seed;
      for (std::size_t k = 0; k < paths[0].pos.size(); ++k) {
        ASSERT_NEAR(paths[j].pos[k][0] - starts[j][0], paths[0].pos[k][0] - starts[0][0], 1e-12) << seed;
        ASSERT_NEAR(paths[j].pos[k][1] - starts[j][1], paths[0].pos[k][1] - starts[0][1], 1e-12) << seed;
      }
    }
    Rng rng(seed);
    const RefPath other = make_task_style_b(Region::kUpperRight, starts[0], {0.25, 1.1}, rng, style_b());
    EXPECT_EQ(other.pos, paths[0].pos) << seed << ": the object does not matter";
  }
}

TEST(TeacherStyleB, Task2IsATallerSOfACounterClockwiseThenAClockwiseArc) {
  Rng rng(202);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperRight, rng);
    Rng a_rng(static_cast<std::uint64_t>(i));
    const RefPath p = make_task_style_b(Region::kUpperRight, s.start, s.object, rng, style_b());
    const RefPath a = make_task(Region::kUpperRight, s.start, s.object, a_rng, TaskOptions{});
    const std::string what = "S #" + std::to_string(i);
    check_common(p, Region::kUpperRight, s, what);
    EXPECT_FALSE(p.cyclic) << what;
    // First heading left (and a little down); then the heading turns ccw, then cw.
    EXPECT_LT(p.vel.front()[0], -0.9 * norm_of(p.vel.front())) << what;
    double prev = 0.0, turn = 0.0, turn_max = 0.0;
    bool first = true;
    for (const Vec2& v : p.vel) {
      if (norm_of(v) < 0.02) continue;
      const double h = std::atan2(v[1], v[0]);
      if (!first) turn += std::remainder(h - prev, 2 * kPi);
      turn_max = std::max(turn_max, turn);
      first = false;
      prev = h;
    }
    EXPECT_GT(turn_max, 150.0 * kDeg) << what;
    EXPECT_LT(turn_max, 200.0 * kDeg) << what;
    EXPECT_GT(turn_max - turn, 160.0 * kDeg) << what;
    EXPECT_LT(turn_max - turn, 210.0 * kDeg) << what;
    // Its arcs (radii ~0.086 and ~0.097 m) make it ~0.37 m tall, taller than style A's.
    const double drop = s.start[1] - p.pos.back()[1];
    EXPECT_GT(drop, 0.33) << what;
    EXPECT_LT(drop, 0.40) << what;
    EXPECT_GT(drop, s.start[1] - a.pos.back()[1] + 0.04) << what;
    double xmin = 1e9, xmax = -1e9;
    for (const Vec2& q : p.pos) {
      xmin = std::min(xmin, q[0] - s.start[0]);
      xmax = std::max(xmax, q[0] - s.start[0]);
    }
    EXPECT_LT(xmin, -0.05) << what << ": the upper bowl to the left of the start";
    EXPECT_GT(xmin, -0.12) << what;
    EXPECT_GT(xmax, 0.05) << what << ": the lower bowl to its right";
    EXPECT_LT(xmax, 0.18) << what;
  }
}

TEST(TeacherStyleB, Task3EncirclesTheObjectCounterClockwiseAtALargerRadius) {
  Rng rng(303);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerLeft, rng);
    Rng a_rng(static_cast<std::uint64_t>(i));
    const RefPath p = make_task_style_b(Region::kLowerLeft, s.start, s.object, rng, style_b());
    const RefPath a = make_task(Region::kLowerLeft, s.start, s.object, a_rng, TaskOptions{});
    const std::string what = "encircle #" + std::to_string(i);
    check_common(p, Region::kLowerLeft, s, what);
    ASSERT_TRUE(p.cyclic) << what;
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    ASSERT_LT(k0, p.pos.size() / 2) << what;
    const std::vector<Vec2> circle(p.pos.begin() + static_cast<long>(k0), p.pos.end());
    const auto ang = unwrapped_angles(circle, s.object);
    const double sweep = ang.back() - ang.front();
    EXPECT_GE(sweep, 360.0 * kDeg) << what << ": swept " << sweep / kDeg;
    EXPECT_LE(sweep, 452.0 * kDeg) << what << ": swept " << sweep / kDeg;
    for (std::size_t k = 1; k < ang.size(); ++k) ASSERT_GT(ang[k], ang[k - 1]) << what << ": counter-clockwise";
    double rmin = 1e9, rmax = 0.0;
    for (const Vec2& q : circle) {
      rmin = std::min(rmin, dist(q, s.object));
      rmax = std::max(rmax, dist(q, s.object));
    }
    EXPECT_GT(rmin, 0.115) << what;
    EXPECT_LT(rmax, 0.145) << what;
    EXPECT_LT(rmax / rmin, 1.06) << what << ": a near-constant radius";
    EXPECT_GT(dist(p.pos.back(), s.object), dist(a.pos.back(), s.object) + 0.01) << what << ": wider than style A";
    // The approach: the straight tangent, no wider than the circle's radius away from it.
    EXPECT_NEAR(dist(p.pos[k0], s.object), 0.13, 0.02) << what;
  }
}

TEST(TeacherStyleB, Task4IsASquarerSquareAroundTheCentreCounterClockwise) {
  Rng rng(404);
  const Vec2 c = scene::kCenter;
  double share_b = 0.0, share_a = 0.0;
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerRight, rng);
    Rng a_rng(static_cast<std::uint64_t>(i));
    const RefPath p = make_task_style_b(Region::kLowerRight, s.start, s.object, rng, style_b());
    const RefPath a = make_task(Region::kLowerRight, s.start, s.object, a_rng, TaskOptions{});
    const std::string what = "square #" + std::to_string(i);
    check_common(p, Region::kLowerRight, s, what);
    ASSERT_TRUE(p.cyclic) << what;
    EXPECT_LT(p.vel.front()[1], -0.95 * norm_of(p.vel.front())) << what << ": first straight down";
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    ASSERT_LT(k0, p.pos.size() / 4) << what;
    const auto ang = unwrapped_angles(p.pos, c);
    for (std::size_t k = k0 + 1; k < ang.size(); ++k) ASSERT_GT(ang[k], ang[k - 1]) << what << ": counter-clockwise";
    const double cycles = (ang.back() - ang[k0]) / (2 * kPi);
    EXPECT_GE(cycles, 1.05) << what;
    EXPECT_LE(cycles, 1.3) << what;
    const std::size_t k1 = one_turn_later(ang, k0);
    ASSERT_LT(k1, ang.size()) << what;
    EXPECT_LT(dist(p.pos[k1], p.pos[k0]), 0.012) << what << ": closed";
    const auto [xmin, xmax, ymin, ymax, rmin, rmax] = extent_of(p.pos, k0, k1 - 1, c);
    EXPECT_NEAR(0.5 * (xmin + xmax), c[0], 0.01) << what << ": centred on the scene's centre";
    EXPECT_NEAR(0.5 * (ymin + ymax), c[1], 0.01) << what;
    EXPECT_NEAR(0.5 * (xmax - xmin), 0.172, 0.015) << what << ": half side";
    EXPECT_NEAR(0.5 * (ymax - ymin), 0.172, 0.015) << what;
    EXPECT_GT(rmax / rmin, 1.25) << what << ": sharp corners";
    EXPECT_LT(rmax / rmin, 1.41) << what << ": rounded corners";
    const double share = straight_share(p.pos, k0, k1);
    EXPECT_GT(share, 0.7) << what << ": straight sides";
    share_b += share / kSeeds;
    const std::size_t a1 = one_turn_later(unwrapped_angles(a.pos, c), a.cycle_start);
    ASSERT_LT(a1, a.pos.size()) << what;
    share_a += straight_share(a.pos, a.cycle_start, a1) / kSeeds;
  }
  std::printf("square: %.2f of style B's cycle on the straight sides, %.2f of style A's\n", share_b, share_a);
  EXPECT_GT(share_b, share_a + 0.1) << "style B's square is squarer";
}

TEST(TeacherStyleB, Task5LoopsClockwiseAroundTheStartAfterHeadingUp) {
  Rng rng(505);
  double r_b = 0.0, r_a = 0.0;  // mean radii at the end
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperMiddle, rng);
    Rng a_rng(static_cast<std::uint64_t>(i));
    const RefPath p = make_task_style_b(Region::kUpperMiddle, s.start, s.object, rng, style_b());
    const RefPath a = make_task(Region::kUpperMiddle, s.start, s.object, a_rng, TaskOptions{});
    const std::string what = "loop #" + std::to_string(i);
    check_common(p, Region::kUpperMiddle, s, what);
    ASSERT_TRUE(p.cyclic) << what;
    const Vec2 v0 = p.vel.front();
    EXPECT_LT(std::abs(std::atan2(v0[0], v0[1])), 30.0 * kDeg) << what << ": heads upward first";
    const Vec2 d3 = {p.pos[3][0] - s.start[0], p.pos[3][1] - s.start[1]};
    EXPECT_LT(std::abs(std::atan2(d3[0], d3[1])), 30.0 * kDeg) << what;
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    ASSERT_LT(k0, p.pos.size() / 4) << what;
    const std::vector<Vec2> circle(p.pos.begin() + static_cast<long>(k0), p.pos.end());
    const auto ang = unwrapped_angles(circle, s.start);
    for (std::size_t k = 1; k < ang.size(); ++k) ASSERT_LT(ang[k], ang[k - 1]) << what << ": clockwise";
    const double cycles = (ang.front() - ang.back()) / (2 * kPi);
    EXPECT_GE(cycles, 1.1 - 0.01) << what;
    EXPECT_LE(cycles, 1.3 + 0.01) << what;
    double rmin = 1e9, rmax = 0.0;
    for (const Vec2& q : circle) {
      rmin = std::min(rmin, dist(q, s.start));
      rmax = std::max(rmax, dist(q, s.start));
    }
    EXPECT_GT(rmin, 0.075) << what;
    EXPECT_LT(rmax, 0.095) << what;
    r_b += dist(p.pos.back(), s.start) / kSeeds;
    r_a += dist(a.pos.back(), s.start) / kSeeds;
  }
  std::printf("loop: radius %.3f m (style B), %.3f m (style A)\n", r_b, r_a);
  EXPECT_NEAR(r_b, 0.086, 0.004);
  EXPECT_GT(r_b, r_a + 0.01) << "wider than style A";
  // In the hand-start frame: the same path from another start (and another object).
  Rng r1(9), r2(9);
  const RefPath p1 = make_task_style_b(Region::kUpperMiddle, {0.0, 0.75}, {0.0, 1.05}, r1, style_b());
  const RefPath p2 = make_task_style_b(Region::kUpperMiddle, {0.07, 0.69}, {0.04, 1.0}, r2, style_b());
  ASSERT_EQ(p1.pos.size(), p2.pos.size());
  for (std::size_t k = 0; k < p1.pos.size(); ++k) {
    ASSERT_NEAR(p2.pos[k][0] - 0.07, p1.pos[k][0], 1e-12);
    ASSERT_NEAR(p2.pos[k][1] - 0.69, p1.pos[k][1] - 0.75, 1e-12);
  }
}

TEST(TeacherStyleB, Task6GoesAroundTheObjectsRightSideAndStopsBelowIt) {
  Rng rng(606);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerMiddle, rng);
    const RefPath p = make_task_style_b(Region::kLowerMiddle, s.start, s.object, rng, style_b());
    const std::string what = "around #" + std::to_string(i);
    check_common(p, Region::kLowerMiddle, s, what);
    EXPECT_FALSE(p.cyclic) << what;
    EXPECT_LT(p.vel.front()[1], -0.7 * norm_of(p.vel.front())) << what << ": first down towards the object";
    // At rest below the object, ~0.12 m from it.
    const Vec2 e = p.pos.back();
    const double end_angle = std::atan2(e[1] - s.object[1], e[0] - s.object[0]);
    EXPECT_NEAR(dist(e, s.object), 0.12, 0.012) << what;
    EXPECT_GT(end_angle, -110.0 * kDeg) << what;
    EXPECT_LT(end_angle, -70.0 * kDeg) << what;
    // From where it comes near the object: clockwise, past the right side at ~0.12 m.
    std::size_t k_in = 0;
    while (k_in < p.pos.size() && dist(p.pos[k_in], s.object) > 0.14) ++k_in;
    ASSERT_LT(k_in, p.pos.size()) << what;
    const std::size_t end = moving_end(p);
    const std::vector<Vec2> arc(p.pos.begin() + static_cast<long>(k_in), p.pos.begin() + static_cast<long>(end) + 2);
    const auto ang = unwrapped_angles(arc, s.object);
    for (std::size_t k = 1; k < ang.size(); ++k) ASSERT_LT(ang[k], ang[k - 1] + 1e-9) << what << ": clockwise";
    EXPECT_GT(ang.front(), 30.0 * kDeg) << what << ": from above the object";
    EXPECT_GT(ang.front() - ang.back(), 115.0 * kDeg) << what;
    double r_right = 0.0, rmin = 1e9;
    for (const Vec2& q : arc) {
      rmin = std::min(rmin, dist(q, s.object));
      if (std::abs(q[1] - s.object[1]) < 0.01) r_right = std::max(r_right, q[0] - s.object[0]);
    }
    EXPECT_NEAR(r_right, 0.12, 0.012) << what << ": past the right side";
    EXPECT_GT(rmin, 0.105) << what << ": never near the object";
  }
}

// Tasks 3 and 6 are drawn in the hand-object frame: the same start-object offset, the same path.
TEST(TeacherStyleB, EncircleAndAroundAreTheSameInTheHandObjectFrame) {
  for (const Region r : {Region::kLowerLeft, Region::kLowerMiddle}) {
    for (std::uint64_t seed = 0; seed < 10; ++seed) {
      const Vec2 shift{0.05, -0.03};
      Rng pick(seed + 50), r1(seed), r2(seed);
      const Vec2 start = random_start(pick, 0.5), object = random_object(r, pick, 0.5);
      const RefPath p1 = make_task_style_b(r, start, object, r1, style_b());
      const RefPath p2 = make_task_style_b(r, {start[0] + shift[0], start[1] + shift[1]},
                                           {object[0] + shift[0], object[1] + shift[1]}, r2, style_b());
      ASSERT_EQ(p1.pos.size(), p2.pos.size()) << task_name(r);
      for (std::size_t k = 0; k < p1.pos.size(); ++k) {
        ASSERT_NEAR(p2.pos[k][0] - shift[0], p1.pos[k][0], 1e-9) << task_name(r);
        ASSERT_NEAR(p2.pos[k][1] - shift[1], p1.pos[k][1], 1e-9) << task_name(r);
      }
    }
  }
}

TEST(TeacherStyleB, MakeTaskDispatchesToStyleB) {
  for (int c = 1; c <= scene::kNumRegions; ++c) {
    const Region r = region_from_int(c);
    Rng a(77), b(77);
    const RefPath p = make_task(r, {0.01, 0.76}, scene::region_center(r), a, style_b());
    const RefPath q = make_task_style_b(r, {0.01, 0.76}, scene::region_center(r), b, style_b());
    EXPECT_EQ(p.pos, q.pos) << task_name(r);
  }
}

TEST(TeacherStyleB, NominalShapesAreExactAndDemonstrationsVary) {
  Rng r0(1);
  const Vec2 object{-0.3, 0.45};
  const RefPath enc = make_task_style_b(Region::kLowerLeft, {0.0, 0.75}, object, r0, style_b(0.0));
  for (std::size_t k = enc.cycle_start; k < enc.pos.size(); ++k) ASSERT_NEAR(dist(enc.pos[k], object), 0.13, 1e-6);
  Rng r1(1);
  const RefPath loop = make_task_style_b(Region::kUpperMiddle, {0.0, 0.75}, {0.0, 1.05}, r1, style_b(0.0));
  for (std::size_t k = loop.cycle_start; k < loop.pos.size(); ++k) {
    ASSERT_NEAR(dist(loop.pos[k], {0.0, 0.75}), 0.086, 1e-6);
  }
  Rng r2(1);
  const RefPath around = make_task_style_b(Region::kLowerMiddle, {0.0, 0.75}, {0.0, 0.45}, r2, style_b(0.0));
  EXPECT_NEAR(around.pos.back()[0], 0.12 * std::cos(-95.0 * kDeg), 1e-9);
  EXPECT_NEAR(around.pos.back()[1], 0.45 + 0.12 * std::sin(-95.0 * kDeg), 1e-9);
  for (int c = 1; c <= scene::kNumRegions; ++c) {
    const Region r = region_from_int(c);
    Rng a(5), b(5), other(6);
    const Vec2 obj = scene::region_center(r);
    const RefPath pa = make_task_style_b(r, {0.0, 0.75}, obj, a, style_b());
    EXPECT_EQ(pa.pos, make_task_style_b(r, {0.0, 0.75}, obj, b, style_b()).pos) << task_name(r);
    EXPECT_NE(pa.pos, make_task_style_b(r, {0.0, 0.75}, obj, other, style_b()).pos) << task_name(r);
    Rng rng(100 + static_cast<std::uint64_t>(c));
    double dmin = 1e9, dmax = 0.0;
    for (int i = 0; i < 20; ++i) {
      const double d = make_task_style_b(r, random_start(rng), random_object(r, rng), rng, style_b()).duration();
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    std::printf("style B task %d (%s): durations %.2f..%.2f s over 20 demonstrations\n", c, task_name(r), dmin, dmax);
    EXPECT_GT(dmax / dmin, 1.15) << task_name(r);
  }
}

TEST(TeacherStyleB, OnsetSetsTheFirstSpeedAndEveryVariabilityStaysInside) {
  for (int c = 1; c <= scene::kNumRegions; ++c) {
    const Region r = region_from_int(c);
    Rng rng(30 + static_cast<std::uint64_t>(c));
    for (int i = 0; i < 20; ++i) {
      const Scene s = random_scene(r, rng);
      TaskOptions rest = style_b(2.0), usual = style_b(2.0), quick = style_b(2.0);
      rest.onset = 0.0;
      quick.onset = 0.6;
      Rng a(static_cast<std::uint64_t>(i)), b(static_cast<std::uint64_t>(i)), d(static_cast<std::uint64_t>(i));
      const RefPath p0 = make_task_style_b(r, s.start, s.object, a, rest);
      const RefPath p3 = make_task_style_b(r, s.start, s.object, b, usual);
      const RefPath p6 = make_task_style_b(r, s.start, s.object, d, quick);
      EXPECT_LT(norm_of(p0.vel.front()), 0.02) << task_name(r) << " #" << i << ": from rest";
      EXPECT_NEAR(norm_of(p6.vel.front()) / norm_of(p3.vel.front()), 2.0, 0.2) << task_name(r) << " #" << i;
      for (const RefPath* p : {&p0, &p3, &p6}) {
        EXPECT_TRUE(inside_workspace(*p, 0.02)) << task_name(r) << " #" << i;
        EXPECT_LE(p->max_speed(), 0.5 + 1e-9) << task_name(r) << " #" << i;
      }
    }
  }
}

TEST(TeacherStyleB, OptionsAreValidatedAndASlowerLimitIsHonoured) {
  Rng rng(1);
  const Vec2 st{0.0, 0.75};
  auto make = [&](Region r, const TaskOptions& o) { return make_task_style_b(r, st, scene::region_center(r), rng, o); };
  TaskOptions o = style_b();
  o.max_speed = scene::kMaxHandSpeed * 1.01;
  EXPECT_THROW(make(Region::kUpperLeft, o), std::invalid_argument);
  o = style_b();
  o.dt = 0.0;
  EXPECT_THROW(make(Region::kLowerRight, o), std::invalid_argument);
  o.dt = 0.11;
  EXPECT_THROW(make(Region::kLowerRight, o), std::invalid_argument);
  o = style_b();
  o.onset = 1.0;
  EXPECT_THROW(make(Region::kUpperMiddle, o), std::invalid_argument);
  o = style_b(2.1);
  EXPECT_THROW(make(Region::kLowerLeft, o), std::invalid_argument);
  o = style_b(-0.1);
  EXPECT_THROW(make(Region::kLowerLeft, o), std::invalid_argument);
  EXPECT_THROW(make(static_cast<Region>(7), style_b()), std::invalid_argument);
  o = style_b();
  o.max_speed = 0.15;
  for (int c = 1; c <= scene::kNumRegions; ++c) {
    const RefPath p = make(region_from_int(c), o);
    EXPECT_LE(p.max_speed(), 0.15 + 1e-12) << c;
    EXPECT_GT(p.max_speed(), 0.12) << c;
  }
  o = style_b();
  o.dt = 0.005;
  const RefPath fine = make(Region::kLowerMiddle, o);
  EXPECT_EQ(fine.dt, 0.005);
  EXPECT_NEAR(dist(fine.pos.back(), scene::region_center(Region::kLowerMiddle)), 0.12, 0.012);
}
