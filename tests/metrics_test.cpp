// Tests of the experiment's evaluation metrics (tools/runner/metrics.cpp) on analytic cases and
// against a brute-force DTW.
#include "metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace m = ilogmr::metrics;

namespace {

constexpr double kPi = 3.14159265358979323846;

m::Path line(m::Point from, m::Point to, int n) {
  m::Path p;
  for (int i = 0; i < n; ++i) {
    const double s = n == 1 ? 0.0 : static_cast<double>(i) / (n - 1);
    p.push_back({from[0] + s * (to[0] - from[0]), from[1] + s * (to[1] - from[1])});
  }
  return p;
}

m::Path circle(m::Point c, double r, double from_rad, double to_rad, int n) {
  m::Path p;
  for (int i = 0; i < n; ++i) {
    const double a = from_rad + (to_rad - from_rad) * i / (n - 1);
    p.push_back({c[0] + r * std::cos(a), c[1] + r * std::sin(a)});
  }
  return p;
}

// Every monotone warping path from (0,0) to (n-1,m-1): minimal total cost, and among those the
// shortest path; returns total / length.
void brute(const m::Path& a, const m::Path& b, std::size_t i, std::size_t j, double cost, long len, double& best_cost,
           long& best_len) {
  cost += std::hypot(a[i][0] - b[j][0], a[i][1] - b[j][1]);
  len += 1;
  if (i + 1 == a.size() && j + 1 == b.size()) {
    if (cost < best_cost - 1e-12 || (std::fabs(cost - best_cost) <= 1e-12 && len < best_len)) {
      best_cost = cost;
      best_len = len;
    }
    return;
  }
  if (i + 1 < a.size()) brute(a, b, i + 1, j, cost, len, best_cost, best_len);
  if (j + 1 < b.size()) brute(a, b, i, j + 1, cost, len, best_cost, best_len);
  if (i + 1 < a.size() && j + 1 < b.size()) brute(a, b, i + 1, j + 1, cost, len, best_cost, best_len);
}

m::Trajectory traj(const m::Path& hand, m::Point start, m::Point object, double dt = 0.01) {
  m::Trajectory t;
  t.hand = hand;
  t.start = start;
  t.object = object;
  for (std::size_t i = 0; i < hand.size(); ++i) t.t.push_back(dt * static_cast<double>(i));
  return t;
}

}  // namespace

TEST(Dtw, IdenticalPathsAreZero) {
  const m::Path a = circle({0.2, 0.1}, 0.3, 0.0, 5.0, 50);
  EXPECT_DOUBLE_EQ(m::dtw_mean_distance(a, a), 0.0);
}

TEST(Dtw, PerpendicularShiftGivesTheShift) {
  // Matching a_i to the shifted b_j costs sqrt(|a_i - a_j|^2 + d^2) >= d: the diagonal is optimal.
  const m::Path a = line({0, 0}, {1, 0}, 40);
  const m::Path b = line({0, 0.07}, {1, 0.07}, 40);
  EXPECT_NEAR(m::dtw_mean_distance(a, b), 0.07, 1e-12);
}

TEST(Dtw, InvariantToTimeWarping) {
  // b visits the same points as a, lingering on some: DTW matches them at zero cost.
  const m::Path a = circle({0, 0}, 1.0, 0.0, kPi, 30);
  m::Path b;
  for (std::size_t i = 0; i < a.size(); ++i) {
    b.push_back(a[i]);
    if (i % 3 == 0) b.push_back(a[i]);
    if (i % 7 == 0) b.push_back(a[i]);
  }
  EXPECT_NEAR(m::dtw_mean_distance(a, b), 0.0, 1e-12);
  EXPECT_NEAR(m::dtw_mean_distance(b, a), 0.0, 1e-12);
}

TEST(Dtw, HandComputedCase) {
  // 1-D on x: a = {0, 1, 2}, b = {0, 2}. Best path (0,0),(1,0)|(1,1),(2,1): costs 0 + 1 + 0 = 1
  // over 3 matches.
  const m::Path a{{0, 0}, {1, 0}, {2, 0}};
  const m::Path b{{0, 0}, {2, 0}};
  EXPECT_NEAR(m::dtw_mean_distance(a, b), 1.0 / 3.0, 1e-12);
  // Single points: the plain distance.
  EXPECT_NEAR(m::dtw_mean_distance({{0, 0}}, {{3, 4}}), 5.0, 1e-12);
}

TEST(Dtw, MatchesBruteForceOnRandomPaths) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> len(1, 6);
  for (int trial = 0; trial < 200; ++trial) {
    m::Path a(static_cast<std::size_t>(len(rng))), b(static_cast<std::size_t>(len(rng)));
    for (auto& p : a) p = {u(rng), u(rng)};
    for (auto& p : b) p = {u(rng), u(rng)};
    double best_cost = std::numeric_limits<double>::infinity();
    long best_len = 0;
    brute(a, b, 0, 0, 0.0, 0, best_cost, best_len);
    EXPECT_NEAR(m::dtw_mean_distance(a, b), best_cost / static_cast<double>(best_len), 1e-9) << "trial " << trial;
  }
}

TEST(Dtw, SymmetricAndEmptyThrows) {
  const m::Path a = circle({0, 0}, 0.5, 0.0, 4.0, 25);
  const m::Path b = line({-0.3, 0.2}, {0.4, -0.1}, 17);
  EXPECT_NEAR(m::dtw_mean_distance(a, b), m::dtw_mean_distance(b, a), 1e-12);
  EXPECT_THROW(m::dtw_mean_distance({}, b), std::invalid_argument);
}

TEST(Decimate, KeepsEndsAndCount) {
  const m::Path a = line({0, 0}, {1, 1}, 1001);
  const m::Path d = m::decimate(a, 200);
  ASSERT_EQ(d.size(), 200u);
  EXPECT_EQ(d.front(), a.front());
  EXPECT_EQ(d.back(), a.back());
  EXPECT_EQ(m::decimate(a, 5000).size(), a.size());
}

TEST(Extent, BoundingBoxDiagonal) {
  EXPECT_NEAR(m::extent({{0, 0}, {3, 1}, {1, 4}}), 5.0, 1e-12);
  EXPECT_EQ(m::extent({{1, 1}}), 0.0);
}

TEST(SweptAngle, CirclesAndArcs) {
  EXPECT_NEAR(m::swept_angle(circle({0, 0}, 0.2, 0.0, 2 * kPi, 100)), 2 * kPi, 1e-9);
  EXPECT_NEAR(m::swept_angle(circle({0, 0}, 0.2, 1.0, 1.0 + kPi, 50)), kPi, 1e-9);
  EXPECT_NEAR(m::swept_angle(circle({0, 0}, 0.2, 0.0, -4 * kPi, 200)), -4 * kPi, 1e-9);
  // Out and back: no net angle.
  m::Path back = circle({0, 0}, 0.2, 0.0, 3.0, 60);
  const m::Path ret = circle({0, 0}, 0.2, 3.0, 0.0, 60);
  back.insert(back.end(), ret.begin(), ret.end());
  EXPECT_NEAR(m::swept_angle(back), 0.0, 1e-9);
  // A circle that does not enclose the origin sweeps no net angle.
  EXPECT_NEAR(m::swept_angle(circle({1.0, 0.0}, 0.3, 0.0, 2 * kPi, 100)), 0.0, 1e-9);
  // Points at the origin are skipped rather than producing NaN.
  EXPECT_NEAR(m::swept_angle({{0, 0}, {1, 0}, {0, 0}, {0, 1}}), kPi / 2, 1e-12);
}

TEST(MedianRadius, Circle) {
  EXPECT_NEAR(m::median_radius(circle({0, 0}, 0.25, 0.0, 6.0, 77)), 0.25, 1e-12);
  EXPECT_NEAR(m::median_radius({{1, 0}, {0, 2}, {3, 0}}), 2.0, 1e-12);
}

TEST(Frames, RelativePositions) {
  const m::Trajectory t = traj({{1.0, 2.0}, {1.5, 2.5}}, {0.5, 0.5}, {-1.0, 1.0});
  EXPECT_EQ(m::to_frame(t, m::Frame::kRobot)[1], (m::Point{1.5, 2.5}));
  EXPECT_EQ(m::to_frame(t, m::Frame::kStart)[0], (m::Point{0.5, 1.5}));
  EXPECT_EQ(m::to_frame(t, m::Frame::kObject)[1], (m::Point{2.5, 1.5}));
  EXPECT_EQ(m::relevant_frame(1), m::Frame::kObject);
  EXPECT_EQ(m::relevant_frame(2), m::Frame::kStart);
  EXPECT_EQ(m::relevant_frame(3), m::Frame::kObject);
  EXPECT_EQ(m::relevant_frame(4), m::Frame::kRobot);
  EXPECT_EQ(m::relevant_frame(5), m::Frame::kStart);
  EXPECT_EQ(m::relevant_frame(6), m::Frame::kObject);
  EXPECT_THROW(m::relevant_frame(7), std::invalid_argument);
}

TEST(Success, ReachTask) {
  // Demonstrations go from 0.4 m away to the object.
  const m::Point obj{-0.3, 1.05};
  std::vector<m::Trajectory> demos;
  for (int k = 0; k < 3; ++k) {
    const m::Point start{obj[0] + 0.4, obj[1] - 0.02 * k};
    demos.push_back(traj(line(start, obj, 100), start, obj));
  }
  const m::TaskReference ref = m::make_reference(1, demos);
  EXPECT_NEAR(ref.reach_size, 0.4, 0.01);
  const m::Point s{0.1, 0.7};
  const m::Evaluation hit = m::evaluate(ref, traj(line(s, {obj[0] + 0.03, obj[1]}, 80), s, obj));
  EXPECT_TRUE(hit.success);
  EXPECT_NEAR(hit.final_distance, 0.03, 1e-12);
  // Stopping halfway fails.
  const m::Evaluation miss = m::evaluate(ref, traj(line(s, {(s[0] + obj[0]) / 2, (s[1] + obj[1]) / 2}, 80), s, obj));
  EXPECT_FALSE(miss.success);
  EXPECT_GT(miss.error, hit.error);
}

TEST(Success, AroundTaskEndsAtTheDemonstratedOffset) {
  // Demonstrations end at rest 0.1 m below the object: the end offset, not the object, is the target.
  const m::Point obj{0.0, 0.45};
  std::vector<m::Trajectory> demos;
  for (int k = 0; k < 3; ++k) {
    const m::Point start{0.01 * k, 0.75};
    demos.push_back(traj(line(start, {obj[0] + 0.002 * k, obj[1] - 0.1}, 100), start, obj));
  }
  const m::TaskReference ref = m::make_reference(6, demos);
  EXPECT_NEAR(ref.demo_final_offset[0], 0.002, 1e-12);
  EXPECT_NEAR(ref.demo_final_offset[1], -0.1, 1e-12);
  const m::Point s{0.05, 0.7};
  const m::Evaluation hit = m::evaluate(ref, traj(line(s, {obj[0] + 0.02, obj[1] - 0.1}, 80), s, obj));
  EXPECT_TRUE(hit.success);
  EXPECT_NEAR(hit.final_offset_error, 0.018, 1e-12);
  // Ending on the object (a reach) is 0.1 m off the demonstrated end: more than 0.15 x ~0.31 m.
  const m::Evaluation on_object = m::evaluate(ref, traj(line(s, obj, 80), s, obj));
  EXPECT_FALSE(on_object.success);
  EXPECT_NEAR(on_object.final_offset_error, std::hypot(0.002, 0.1), 1e-12);
}

TEST(Success, EncircleTask) {
  const m::Point obj{-0.3, 0.45};
  std::vector<m::Trajectory> demos;
  for (int k = 0; k < 3; ++k) demos.push_back(traj(circle(obj, 0.15 + 0.01 * k, 0.3, 0.3 + 2 * kPi, 300), {}, obj));
  for (auto& d : demos) d.start = d.hand.front();
  const m::TaskReference ref = m::make_reference(3, demos);
  EXPECT_NEAR(ref.demo_radius, 0.16, 1e-9);
  EXPECT_NEAR(ref.demo_swept, 2 * kPi, 1e-6);
  auto run = [&](double r, double sweep) {
    const m::Path p = circle(obj, r, 1.0, 1.0 + sweep, 300);
    return m::evaluate(ref, traj(p, p.front(), obj));
  };
  EXPECT_TRUE(run(0.16, 2 * kPi).success);
  EXPECT_TRUE(run(0.13, 310.0 * kPi / 180).success);
  EXPECT_FALSE(run(0.16, 290.0 * kPi / 180).success);       // not far enough round
  EXPECT_FALSE(run(0.30, 2 * kPi).success);                 // too wide
  EXPECT_FALSE(run(0.05, 2 * kPi).success);                 // too tight
  EXPECT_NEAR(run(0.16, -2 * kPi).swept_deg, 360.0, 1e-6);  // either direction counts
}

TEST(Success, ShapeTaskInStartFrame) {
  // An S drawn from different starts is the same shape in the hand-start frame.
  auto s_shape = [](m::Point start, double scale) {
    m::Path p;
    for (int i = 0; i < 200; ++i) {
      const double u = i / 199.0;
      p.push_back({start[0] + scale * 0.15 * std::sin(2 * kPi * u), start[1] + scale * 0.3 * u});
    }
    return p;
  };
  std::vector<m::Trajectory> demos;
  const m::Point obj{0.3, 1.05};
  for (int k = 0; k < 5; ++k) {
    const m::Point st{-0.05 + 0.025 * k, 0.7 + 0.01 * k};
    demos.push_back(traj(s_shape(st, 1.0 + 0.02 * (k - 2)), st, obj));
  }
  const m::TaskReference ref = m::make_reference(2, demos);
  EXPECT_NEAR(ref.size, std::hypot(0.3, 0.3), 0.02);
  const m::Point far_start{0.15, 0.62};
  const m::Evaluation good = m::evaluate(ref, traj(s_shape(far_start, 1.0), far_start, obj));
  EXPECT_TRUE(good.success);
  EXPECT_LT(good.error, 0.02);
  // The same S anchored at the demonstrations' robot-frame positions, not at its start, fails.
  const m::Evaluation wrong = m::evaluate(ref, traj(s_shape({-0.05, 0.7}, 1.0), far_start, obj));
  EXPECT_FALSE(wrong.success);
  // A straight line of the same length fails too.
  const m::Evaluation straight =
      m::evaluate(ref, traj(line(far_start, {far_start[0], far_start[1] + 0.3}, 200), far_start, obj));
  EXPECT_FALSE(straight.success);
  EXPECT_GT(straight.error, 3 * good.error);
}

TEST(LastCycle, StartsAFullTurnBeforeTheEnd) {
  // A 30-point approach, then 1.25 turns in 250 points: the last turn starts 50 points in.
  m::Path p = line({0.3, 0.0}, {0.2, 0.0}, 30);
  const m::Path turns = circle({0.0, 0.0}, 0.2, 0.0, 2.5 * kPi, 250);
  p.insert(p.end(), turns.begin(), turns.end());
  EXPECT_NEAR(static_cast<double>(m::last_cycle_start(p)), 30 + 50, 2.0);
  // Less than a full turn: no cycle.
  const m::Path arc = circle({0.0, 0.0}, 0.2, 0.0, 1.8 * kPi, 100);
  EXPECT_EQ(m::last_cycle_start(arc), arc.size());
  EXPECT_EQ(m::last_cycle_start(line({0, 0}, {1, 0}, 50)), 50u);
}

TEST(LastCycle, ContinuingACircleDrawsMoreOfIt) {
  const m::Path p = circle({0.1, 0.0}, 0.2, 0.0, 2.5 * kPi, 251);  // 0.01 turn per step
  const m::Path more = m::continue_cycle(p, m::last_cycle_start(p), 401);
  const m::Path want = circle({0.1, 0.0}, 0.2, 0.0, 4.0 * kPi, 401);
  ASSERT_EQ(more.size(), 401u);
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(more[i][0], want[i][0], 1e-3) << i;
    EXPECT_NEAR(more[i][1], want[i][1], 1e-3) << i;
  }
  EXPECT_EQ(m::continue_cycle(p, p.size(), 401).size(), p.size());  // no cycle: unchanged
}

TEST(Success, CyclicTaskMeetsTheContinuedCycle) {
  // Task 4 (robot frame): demonstrations of 1.2 turns around the centre; a reproduction runs 1.5
  // turns at the same speed, as one 1.25x the demonstrations' duration does.
  const m::Point c{0.0, 0.75}, obj{0.3, 0.45};
  std::vector<m::Trajectory> demos;
  for (int k = 0; k < 4; ++k) {
    const double r = 0.17 + 0.004 * (k - 1.5);
    const m::Path p = circle(c, r, -0.5 * kPi, -0.5 * kPi + 2.4 * kPi, 241);
    demos.push_back(traj(p, p.front(), obj));
  }
  const m::TaskReference ref = m::make_reference(4, demos);
  const m::Path going_on = circle(c, 0.17, -0.5 * kPi, -0.5 * kPi + 3.0 * kPi, 301);
  m::Path stopping = circle(c, 0.17, -0.5 * kPi, -0.5 * kPi + 2.4 * kPi, 241);
  stopping.resize(301, stopping.back());
  const m::Evaluation on = m::evaluate(ref, traj(going_on, going_on.front(), obj));
  const m::Evaluation stop = m::evaluate(ref, traj(stopping, stopping.front(), obj));
  EXPECT_LT(on.error, 0.01);
  EXPECT_GT(stop.error, 2.0 * on.error);
  // Against the demonstrations as they end, the reproduction that goes on would score worse.
  const double uncontinued = m::dtw_mean_distance(m::decimate(going_on, 200), ref.demos[0]) / ref.size;
  EXPECT_GT(uncontinued, 2.0 * on.error);
  // A task that is not cyclic (2, the S) is compared with its demonstrations as they are.
  EXPECT_FALSE(m::is_cyclic(2));
  EXPECT_TRUE(m::make_reference(2, demos).full_demos.empty());
}

TEST(Reference, Errors) {
  EXPECT_THROW(m::make_reference(2, {}), std::invalid_argument);
  const m::Point p{0.1, 0.1};
  EXPECT_THROW(m::make_reference(2, {traj({p, p}, p, p)}), std::invalid_argument);
}

// count_reversals: a smooth path and a circle (turning 3.6 degrees a tick) have none; a hand
// buzzing in place (steps of 1.4 mm back and forth at 100 Hz, 0.14 m/s) counts one a tick; the
// same buzz at 0.1 mm a tick (0.01 m/s, under the 0.03 m/s floor) none; a single U-turn one.
TEST(Reversals, CountTheTicksThatTurnBack) {
  std::vector<double> t(101);
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.01 * static_cast<double>(i);
  EXPECT_EQ(m::count_reversals(t, line({0.0, 0.0}, {0.5, 0.0}, 101), 0.03), 0);
  EXPECT_EQ(m::count_reversals(t, circle({0.0, 0.0}, 0.1, 0.0, 2.0 * kPi, 101), 0.03), 0);
  const auto buzz = [&](double step) {
    m::Path p;
    for (std::size_t i = 0; i < t.size(); ++i) p.push_back({i % 2 == 0 ? 0.0 : step, 0.0});
    return p;
  };
  EXPECT_EQ(m::count_reversals(t, buzz(1.4e-3), 0.03), 99);
  EXPECT_EQ(m::count_reversals(t, buzz(1e-4), 0.03), 0);
  m::Path u = line({0.0, 0.0}, {0.1, 0.0}, 51);
  const m::Path back = line({0.1, 0.0}, {0.0, 0.0}, 51);
  u.insert(u.end(), back.begin() + 1, back.end());
  EXPECT_EQ(m::count_reversals(t, u, 0.03), 1);
  EXPECT_EQ(m::count_reversals({0.0, 0.01}, buzz(1.4e-3), 0.03), 0) << "t and the path must match";
}

TEST(Summary, Statistics) {
  const m::Summary s = m::summarize({4, 1, 3, 2, 10});
  EXPECT_EQ(s.count, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 10.0);
  EXPECT_NEAR(s.p90, 4 + 0.6 * 6, 1e-12);
  EXPECT_EQ(m::summarize({}).count, 0u);
  EXPECT_DOUBLE_EQ(m::quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(m::quantile({0, 10}, 0.99), 9.9);
  EXPECT_EQ(m::quantile({}, 0.5), 0.0);
}
