// Properties of the teacher's task paths: every task starts at the start, stays in the workspace
// and under the speed limit; task 1 ends at rest on the object; task 2's S is the same in the
// hand-start frame wherever it starts; task 3 sweeps >= 360 deg around the object at a near
// constant radius; task 4 is a closed rounded square centred on the scene's centre.
#include "teacher/tasks.hpp"
#include "teacher_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace ilogmr::teacher;
using ilogmr::scene::Region;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSeeds = 60;

double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }
double norm_of(const Vec2& v) { return std::hypot(v[0], v[1]); }

using test::extent_of;
using test::Scene;
using test::unwrapped_angles;

Scene random_scene(Region c, Rng& rng, bool outside = false) {
  Scene s;
  s.start = outside ? random_outside_start(rng) : random_start(rng);
  s.object = random_object(c, rng);
  return s;
}

void check_common(const RefPath& p, const Scene& s, const std::string& what) {
  ASSERT_GE(p.pos.size(), 100u) << what;
  ASSERT_EQ(p.vel.size(), p.pos.size()) << what;
  EXPECT_LT(dist(p.pos.front(), s.start), 1e-9) << what << ": the path starts at the start";
  EXPECT_LE(p.max_speed(), 0.5 + 1e-9) << what;
  EXPECT_LT(p.max_speed(), ilogmr::scene::kMaxHandSpeed) << what;
  EXPECT_TRUE(inside_workspace(p, 0.02)) << what << ": leaves the workspace";
  // TaskOptions::onset: the demonstrator starts moving at once (a share of the speed profile
  // from the first sample), gently.
  EXPECT_GT(norm_of(p.vel.front()), 0.03) << what << ": starts moving at once";
  EXPECT_LT(norm_of(p.vel.front()), 0.2) << what << ": starts gently";
  for (std::size_t k = 0; k + 1 < p.pos.size(); ++k) {
    ASSERT_NEAR(p.pos[k][0] + p.vel[k][0] * p.dt, p.pos[k + 1][0], 1e-12) << what;
    ASSERT_NEAR(p.pos[k][1] + p.vel[k][1] * p.dt, p.pos[k + 1][1], 1e-12) << what;
  }
  // Human-like smoothness: bounded acceleration [m/s^2].
  double acc = 0.0;
  for (std::size_t k = 0; k + 2 < p.vel.size(); ++k) {
    acc = std::max(acc, dist(p.vel[k + 1], p.vel[k]) / p.dt);
  }
  EXPECT_LT(acc, 4.0) << what;
}

}  // namespace

TEST(TeacherTasks, RngIsDeterministicAndUniform) {
  Rng a(42), b(42), c(43);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double x = a.uniform();
    ASSERT_EQ(x, b.uniform());
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    sum += x;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.01);
  for (int i = 0; i < 100000; ++i) {
    const double g = c.normal();
    sum2 += g * g;
  }
  EXPECT_NEAR(sum2 / 100000, 1.0, 0.03);
  Rng d(7);
  int hist[4] = {};
  for (int i = 0; i < 4000; ++i) ++hist[d.below(4)];
  for (int h : hist) EXPECT_GT(h, 850);
}

TEST(TeacherTasks, ScenesAreInTheirSquares) {
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec2 s = random_start(rng);
    EXPECT_LE(std::abs(s[0] - ilogmr::scene::kCenter[0]), ilogmr::scene::kStartHalf);
    EXPECT_LE(std::abs(s[1] - ilogmr::scene::kCenter[1]), ilogmr::scene::kStartHalf);
    const Vec2 o = random_outside_start(rng);
    const double m = std::max(std::abs(o[0] - ilogmr::scene::kCenter[0]), std::abs(o[1] - ilogmr::scene::kCenter[1]));
    EXPECT_GT(m, ilogmr::scene::kStartHalf);
    EXPECT_LE(m, ilogmr::scene::kOutsideHalf);
    for (int c = 1; c <= ilogmr::scene::kNumRegions; ++c) {
      const Vec2 obj = random_object(region_from_int(c), rng);
      EXPECT_EQ(ilogmr::scene::region_of(obj), region_from_int(c));
      const Vec2 cc = ilogmr::scene::region_center(region_from_int(c));
      EXPECT_LE(std::abs(obj[0] - cc[0]), ilogmr::scene::kRegionHalf);
      EXPECT_LE(std::abs(obj[1] - cc[1]), ilogmr::scene::kRegionHalf);
    }
  }
  EXPECT_THROW(region_from_int(0), std::invalid_argument);
  EXPECT_THROW(region_from_int(7), std::invalid_argument);
}

// The scene scales (--start-scale, --object-scale) fill exactly the scaled squares: every draw
// inside, and draws near their edges (so an ignored scale fails both ways).
TEST(TeacherTasks, ScaledScenesFillTheScaledSquares) {
  namespace scene = ilogmr::scene;
  auto cheb = [](const Vec2& p, const Vec2& c) { return std::max(std::abs(p[0] - c[0]), std::abs(p[1] - c[1])); };
  for (const double k : {0.5, 2.0}) {
    Rng rng(7);
    double start_max = 0.0, outside_min = 1e9, outside_max = 0.0, object_max = 0.0;
    const Vec2 cc = scene::region_center(Region::kLowerRight);
    for (int i = 0; i < 2000; ++i) {
      start_max = std::max(start_max, cheb(random_start(rng, k), scene::kCenter));
      const double m = cheb(random_outside_start(rng, k), scene::kCenter);
      outside_min = std::min(outside_min, m);
      outside_max = std::max(outside_max, m);
      const Vec2 obj = random_object(Region::kLowerRight, rng, k);
      EXPECT_EQ(scene::region_of(obj), Region::kLowerRight);
      object_max = std::max(object_max, cheb(obj, cc));
    }
    EXPECT_LE(start_max, k * scene::kStartHalf);
    EXPECT_GT(start_max, 0.98 * k * scene::kStartHalf);
    EXPECT_GT(outside_min, k * scene::kStartHalf);
    EXPECT_LT(outside_min, 1.05 * k * scene::kStartHalf);
    EXPECT_LE(outside_max, k * scene::kOutsideHalf);
    EXPECT_GT(outside_max, 0.98 * k * scene::kOutsideHalf);
    EXPECT_LE(object_max, k * scene::kRegionHalf);
    EXPECT_GT(object_max, 0.98 * k * scene::kRegionHalf);
  }
  // Scale 1 draws the same scenes as the default.
  Rng a(3), b(3);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(random_start(a), random_start(b, 1.0));
    EXPECT_EQ(random_object(Region::kUpperLeft, a), random_object(Region::kUpperLeft, b, 1.0));
  }
  Rng r(1);
  for (const double bad : {0.0, -1.0, ilogmr::scene::kMaxSceneScale * 1.01, std::nan("")}) {
    EXPECT_THROW(random_start(r, bad), std::invalid_argument) << bad;
    EXPECT_THROW(random_object(Region::kUpperLeft, r, bad), std::invalid_argument) << bad;
    EXPECT_THROW(random_outside_start(r, bad), std::invalid_argument) << bad;
  }
}

TEST(TeacherTasks, Task1ReachesTheObjectAlongASlightlyCurvedBellProfile) {
  Rng rng(11);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperLeft, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kUpperLeft, s.start, s.object, rng);
    const std::string what = "reach #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_FALSE(p.cyclic);
    EXPECT_EQ(p.region, Region::kUpperLeft);
    EXPECT_LT(dist(p.pos.back(), s.object), 1e-9) << what << ": ends at the object";
    EXPECT_EQ(norm_of(p.velocity_at(p.duration() + 1.0)), 0.0);
    // At rest on the object for >= 0.2 s at the end.
    const auto hold = static_cast<std::size_t>(0.2 / p.dt);
    for (std::size_t k = p.pos.size() - hold; k < p.pos.size(); ++k) {
      EXPECT_LT(dist(p.pos[k], s.object), 1e-9) << what;
      EXPECT_LT(norm_of(p.vel[k]), 1e-9) << what;
    }
    // Straight-ish but curved: the largest deviation from the start-object line.
    const double L = dist(s.start, s.object);
    double dev = 0.0;
    for (const Vec2& q : p.pos) {
      const double cross =
          (s.object[0] - s.start[0]) * (q[1] - s.start[1]) - (s.object[1] - s.start[1]) * (q[0] - s.start[0]);
      dev = std::max(dev, std::abs(cross) / L);
    }
    EXPECT_GT(dev, 0.005) << what;
    EXPECT_LT(dev, 0.15 * L) << what;
    // Bell profile: the peak speed is in the middle of the motion, slow at both ends.
    std::size_t moving_end = 0, kmax = 0;
    for (std::size_t k = 0; k < p.vel.size(); ++k) {
      if (norm_of(p.vel[k]) > 1e-9) moving_end = k;
      if (norm_of(p.vel[k]) > norm_of(p.vel[kmax])) kmax = k;
    }
    EXPECT_GT(kmax, moving_end / 4) << what;
    EXPECT_LT(kmax, 3 * moving_end / 4) << what;
    EXPECT_LT(norm_of(p.vel[moving_end]), 0.1 * p.max_speed()) << what;
    EXPECT_GT(p.max_speed(), 0.15) << what;
    EXPECT_GT(p.duration(), 1.2) << what;
    EXPECT_LT(p.duration(), 4.5) << what;
  }
}

TEST(TeacherTasks, Task2SIsTheSameInTheHandStartFrameWhereverItStarts) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Vec2 starts[] = {{0.0, 0.75}, {0.08, 0.67}, {-0.18, 0.93}, {0.15, 0.58}};
    const Vec2 object{0.3, 1.05};
    std::vector<RefPath> paths;
    for (const Vec2& st : starts) {
      Rng rng(seed);
      paths.push_back(make_task(Region::kUpperRight, st, object, rng));
    }
    for (std::size_t j = 1; j < paths.size(); ++j) {
      ASSERT_EQ(paths[j].pos.size(), paths[0].pos.size());
      for (std::size_t k = 0; k < paths[0].pos.size(); ++k) {
        ASSERT_NEAR(paths[j].pos[k][0] - starts[j][0], paths[0].pos[k][0] - starts[0][0], 1e-12);
        ASSERT_NEAR(paths[j].pos[k][1] - starts[j][1], paths[0].pos[k][1] - starts[0][1], 1e-12);
      }
    }
    // Another object does not change it either.
    Rng rng(seed);
    const RefPath other = make_task(Region::kUpperRight, starts[0], {0.25, 1.1}, rng);
    ASSERT_EQ(other.pos.size(), paths[0].pos.size());
    EXPECT_EQ(other.pos.back(), paths[0].pos.back());
  }
}

TEST(TeacherTasks, Task2IsAnSOfTwoOppositeTurnsEndingAtRest) {
  Rng rng(22);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperRight, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kUpperRight, s.start, s.object, rng);
    const std::string what = "S #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_FALSE(p.cyclic);
    EXPECT_LT(norm_of(p.vel.back()), 1e-12) << what;
    // Cumulative signed turning of the heading: up by > 180 deg (first arc, counter-clockwise),
    // then down by > 180 deg (second arc, clockwise).
    double heading_prev = 0.0, turn = 0.0, turn_max = 0.0, turn_end;
    bool first = true;
    for (const Vec2& v : p.vel) {
      if (norm_of(v) < 0.02) continue;
      const double h = std::atan2(v[1], v[0]);
      if (!first) {
        double d = h - heading_prev;
        while (d > kPi) d -= 2 * kPi;
        while (d < -kPi) d += 2 * kPi;
        turn += d;
        turn_max = std::max(turn_max, turn);
      }
      first = false;
      heading_prev = h;
    }
    turn_end = turn;
    EXPECT_GT(turn_max, 180.0 * kPi / 180) << what;
    EXPECT_LT(turn_max, 300.0 * kPi / 180) << what;
    EXPECT_GT(turn_max - turn_end, 180.0 * kPi / 180) << what;
    // Drawn downwards from the start: 0.14-0.34 m tall.
    const double drop = s.start[1] - p.pos.back()[1];
    EXPECT_GT(drop, 0.14) << what;
    EXPECT_LT(drop, 0.34) << what;
    EXPECT_GT(p.duration(), 2.0) << what;
    EXPECT_LT(p.duration(), 5.5) << what;
  }
}

TEST(TeacherTasks, Task3CirclesTheObjectAtLeastOnceAtANearConstantRadius) {
  Rng rng(33);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerLeft, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kLowerLeft, s.start, s.object, rng);
    const std::string what = "encircle #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_TRUE(p.cyclic);
    EXPECT_GT(norm_of(p.vel.back()), 0.1) << what << ": a cycle ends while moving";
    EXPECT_EQ(p.velocity_at(p.duration() + 1.0), p.vel.back());
    const double r_end = dist(p.pos.back(), s.object);
    EXPECT_GT(r_end, 0.085) << what;
    EXPECT_LT(r_end, 0.115) << what;
    // The circling phase starts after the approach.
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    ASSERT_LT(k0, p.pos.size() * 3 / 5) << what;
    std::vector<Vec2> circle(p.pos.begin() + static_cast<long>(k0), p.pos.end());
    const auto ang = unwrapped_angles(circle, s.object);
    EXPECT_GE(ang.back() - ang.front(), 2 * kPi) << what << ": swept " << (ang.back() - ang.front()) * 180 / kPi;
    double rmin = 1e9, rmax = 0.0;
    for (const Vec2& q : circle) {
      rmin = std::min(rmin, dist(q, s.object));
      rmax = std::max(rmax, dist(q, s.object));
    }
    EXPECT_LT(rmax / rmin, 1.25) << what;
    EXPECT_GT(rmin, 0.075) << what;
    EXPECT_LT(rmax, 0.125) << what;
    // Counter-clockwise throughout the circle.
    for (std::size_t k = 1; k < ang.size(); ++k) ASSERT_GT(ang[k], ang[k - 1] - 1e-9) << what;
    EXPECT_GT(p.duration(), 2.5) << what;
    EXPECT_LT(p.duration(), 7.0) << what;
  }
}

TEST(TeacherTasks, Task3NominalShapeIsAnExactCircle) {
  Rng rng(1);
  TaskOptions o;
  o.variability = 0.0;
  const Vec2 object{-0.3, 0.45};
  const RefPath p = make_encircle({0.0, 0.75}, object, rng, o);
  const double th_total = unwrapped_angles(p.pos, object).back() - unwrapped_angles(p.pos, object).front();
  EXPECT_NEAR(th_total, (65.0 + 405.0) * kPi / 180, 0.03);  // up to the last partial step
  EXPECT_GT(p.cycle_start, 0u);
  for (std::size_t k = p.cycle_start; k < p.pos.size(); ++k) ASSERT_NEAR(dist(p.pos[k], object), 0.1, 1e-6);
}

TEST(TeacherTasks, Task4IsAClosedRoundedSquareAroundTheCentre) {
  Rng rng(44);
  const Vec2 c = ilogmr::scene::kCenter;
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerRight, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kLowerRight, s.start, s.object, rng);
    const std::string what = "square #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_TRUE(p.cyclic);
    EXPECT_GT(norm_of(p.vel.back()), 0.1) << what;
    const auto ang = unwrapped_angles(p.pos, c);
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    ASSERT_LT(k0, p.pos.size() / 3) << what;
    EXPECT_GE(ang.back() - ang[k0], 2 * kPi) << what << ": at least one full cycle";
    // Closed: one turn after k0 the hand is back where it was (up to the small noise).
    std::size_t k1 = k0;
    while (k1 < ang.size() && ang[k1] < ang[k0] + 2 * kPi) ++k1;
    ASSERT_LT(k1, ang.size()) << what;
    EXPECT_LT(dist(p.pos[k1], p.pos[k0]), 0.012) << what;
    for (std::size_t k = k0 + 1; k < ang.size(); ++k) ASSERT_GT(ang[k], ang[k - 1]) << what << ": counter-clockwise";
    // Size and centre of the cycle; rounded corners (corner radius well above the edge radius).
    const auto [xmin, xmax, ymin, ymax, rmin, rmax] = extent_of(p.pos, k0, k1, c);
    EXPECT_GT(xmax - xmin, 0.29) << what;
    EXPECT_LT(xmax - xmin, 0.41) << what;
    EXPECT_GT(ymax - ymin, 0.29) << what;
    EXPECT_LT(ymax - ymin, 0.41) << what;
    EXPECT_NEAR(0.5 * (xmin + xmax), c[0], 0.02) << what;
    EXPECT_NEAR(0.5 * (ymin + ymax), c[1], 0.02) << what;
    EXPECT_GT(rmax / rmin, 1.1) << what << ": a square, not a circle";
    EXPECT_LT(rmax / rmin, 1.41) << what << ": rounded corners";
    EXPECT_GT(p.duration(), 4.0) << what;
    EXPECT_LT(p.duration(), 10.0) << what;
  }
}

// Task 5: out of the start heading upward (as a reach to the upper regions begins), then clockwise
// around the start at a near constant radius, still moving at the end.
TEST(TeacherTasks, Task5LoopsClockwiseAroundItsStart) {
  Rng rng(55);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kUpperMiddle, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kUpperMiddle, s.start, s.object, rng);
    const std::string what = "loop #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_TRUE(p.cyclic);
    EXPECT_GT(norm_of(p.vel.back()), 0.1) << what << ": a cycle ends while moving";
    const double heading = std::atan2(p.vel.front()[1], p.vel.front()[0]) * 180.0 / kPi;
    EXPECT_GT(heading, 60.0) << what << ": starts upward";
    EXPECT_LT(heading, 135.0) << what << ": starts upward";
    const std::size_t k0 = p.cycle_start;
    ASSERT_GT(k0, 0u) << what;
    std::vector<Vec2> circle(p.pos.begin() + static_cast<long>(k0), p.pos.end());
    const auto ang = unwrapped_angles(circle, s.start);
    EXPECT_LE(ang.back() - ang.front(), -2 * kPi) << what << ": clockwise, at least once";
    for (std::size_t k = 1; k < ang.size(); ++k) ASSERT_LT(ang[k], ang[k - 1] + 1e-9) << what;
    for (const Vec2& q : circle) {
      ASSERT_GT(dist(q, s.start), 0.055) << what;
      ASSERT_LT(dist(q, s.start), 0.085) << what;
    }
  }
}

// Task 6: down to the object, clockwise past its right side on a half circle, at rest below it.
TEST(TeacherTasks, Task6GoesAroundTheObjectsRightSideAndStopsBelowIt) {
  Rng rng(66);
  for (int i = 0; i < kSeeds; ++i) {
    const Scene s = random_scene(Region::kLowerMiddle, rng, i % 3 == 2);
    const RefPath p = make_task(Region::kLowerMiddle, s.start, s.object, rng);
    const std::string what = "around #" + std::to_string(i);
    check_common(p, s, what);
    EXPECT_FALSE(p.cyclic);
    EXPECT_EQ(norm_of(p.vel.back()), 0.0) << what << ": ends at rest";
    const Vec2 end{p.pos.back()[0] - s.object[0], p.pos.back()[1] - s.object[1]};
    EXPECT_GT(norm_of(end), 0.08) << what;
    EXPECT_LT(norm_of(end), 0.12) << what;
    EXPECT_LT(end[1], -0.07) << what << ": below the object";
    double right = -1.0;
    for (const Vec2& q : p.pos) right = std::max(right, q[0] - s.object[0]);
    EXPECT_GT(right, 0.08) << what << ": passes the object's right side";
    const auto ang = unwrapped_angles(p.pos, s.object);
    EXPECT_LT(ang.back() - ang.front(), -kPi / 2) << what << ": clockwise around it";
  }
}

TEST(TeacherTasks, DemonstrationsVaryButASeedIsReproducible) {
  for (int c = 1; c <= ilogmr::scene::kNumRegions; ++c) {
    const Region corner = region_from_int(c);
    Rng a(5), b(5), other(6);
    const RefPath pa = make_task(corner, {0.0, 0.75}, ilogmr::scene::region_center(corner), a);
    const RefPath pb = make_task(corner, {0.0, 0.75}, ilogmr::scene::region_center(corner), b);
    const RefPath po = make_task(corner, {0.0, 0.75}, ilogmr::scene::region_center(corner), other);
    EXPECT_EQ(pa.pos, pb.pos) << task_name(corner);
    EXPECT_NE(pa.pos, po.pos) << task_name(corner);
    // Durations spread over demonstrations (random speed profile).
    Rng r(100 + static_cast<std::uint64_t>(c));
    double dmin = 1e9, dmax = 0.0;
    for (int i = 0; i < 20; ++i) {
      const double d = make_task(corner, random_start(r), random_object(corner, r), r).duration();
      dmin = std::min(dmin, d);
      dmax = std::max(dmax, d);
    }
    std::printf("task %d (%s): durations %.2f..%.2f s over 20 demonstrations\n", c, task_name(corner), dmin, dmax);
    EXPECT_GT(dmax / dmin, 1.15) << task_name(corner);
  }
}

TEST(TeacherTasks, WithoutOnsetEveryTaskStartsFromRest) {
  TaskOptions o;
  o.onset = 0.0;
  Rng rng(21);
  for (int c = 1; c <= ilogmr::scene::kNumRegions; ++c) {
    const Region corner = region_from_int(c);
    for (int i = 0; i < 10; ++i) {
      const RefPath p = make_task(corner, random_start(rng), random_object(corner, rng), rng, o);
      EXPECT_LT(norm_of(p.vel.front()), 0.05) << task_name(corner) << " #" << i;
    }
  }
  // The onset scales the first velocity: the reach starts at 2 onset L / T (L / T its mean speed).
  TaskOptions a;
  a.onset = 0.3;
  a.variability = 0.0;
  Rng r0(3), r1(3);
  TaskOptions z = a;
  z.onset = 0.0;
  const RefPath pa = make_reach({0, 0.75}, {-0.3, 1.05}, r0, a);
  const RefPath pz = make_reach({0, 0.75}, {-0.3, 1.05}, r1, z);
  const double mean_speed = std::hypot(0.3, 0.3) * 1.0 / pa.duration();  // bow adds a little length
  EXPECT_GT(norm_of(pa.vel.front()), 0.5 * 2.0 * 0.3 * mean_speed);
  EXPECT_LT(norm_of(pz.vel.front()), 0.01);
  EXPECT_LT(dist(pa.pos.back(), Vec2{-0.3, 1.05}), 1e-9) << "still ends on the object";
}

TEST(TeacherTasks, OptionsAreValidated) {
  Rng rng(1);
  TaskOptions o;
  o.max_speed = 1.0;
  EXPECT_THROW(make_reach({0, 0.75}, {-0.3, 1.05}, rng, o), std::invalid_argument);
  o = TaskOptions{};
  o.dt = 0.0;
  EXPECT_THROW(make_square({0, 0.75}, rng, o), std::invalid_argument);
  o = TaskOptions{};
  o.onset = 1.0;
  EXPECT_THROW(make_reach({0, 0.75}, {-0.3, 1.05}, rng, o), std::invalid_argument);
  o = TaskOptions{};
  o.max_speed = 0.2;  // a slower limit is honoured
  EXPECT_LE(make_reach({0, 0.75}, {-0.3, 1.05}, rng, o).max_speed(), 0.2 + 1e-12);
  EXPECT_LE(make_encircle({0, 0.75}, {-0.3, 0.45}, rng, o).max_speed(), 0.2 + 1e-12);
}

TEST(TeacherTasks, TrackPathResamplesRecordedPositions) {
  const std::vector<double> t{1.0, 1.05, 1.2, 1.25};
  const std::vector<Vec2> q{{0.0, 0.7}, {0.01, 0.7}, {0.04, 0.73}, {0.04, 0.74}};
  const RefPath p = track_path(t, q, 0.01);
  ASSERT_EQ(p.pos.size(), 26u);
  EXPECT_EQ(p.pos.front(), q.front());
  EXPECT_NEAR(p.pos[5][0], 0.01, 1e-12);   // t = 1.05
  EXPECT_NEAR(p.pos[20][0], 0.04, 1e-12);  // t = 1.20
  EXPECT_NEAR(p.pos[10][1], 0.71, 1e-12);  // t = 1.10: a third of the way to 0.73
  EXPECT_NEAR(p.pos.back()[1], 0.74, 1e-12);
  EXPECT_NEAR(p.vel[0][0], 0.2, 1e-9);  // 0.01 m in 0.05 s
  EXPECT_EQ(norm_of(p.velocity_at(10.0)), 0.0);
  EXPECT_THROW(track_path({0.0}, {{0.0, 0.0}}, 0.01), std::invalid_argument);
  EXPECT_THROW(track_path({0.0, 0.0}, {{0.0, 0.0}, {1.0, 0.0}}, 0.01), std::invalid_argument);
  EXPECT_THROW(track_path({0.0, 1.0}, {{0.0, 0.0}, {NAN, 0.0}}, 0.01), std::invalid_argument);
}

TEST(TeacherTasks, InterpolationMatchesSamples) {
  Rng rng(3);
  const RefPath p = make_task(Region::kLowerRight, {0.02, 0.74}, {0.3, 0.45}, rng);
  for (std::size_t k = 0; k + 1 < p.pos.size(); k += 37) {
    const double t = static_cast<double>(k) * p.dt;
    EXPECT_NEAR(p.position_at(t)[0], p.pos[k][0], 1e-12);
    EXPECT_EQ(p.velocity_at(t + 0.3 * p.dt), p.vel[k]);
    const Vec2 mid = p.position_at(t + 0.5 * p.dt);
    EXPECT_NEAR(mid[1], 0.5 * (p.pos[k][1] + p.pos[k + 1][1]), 1e-12);
  }
}
