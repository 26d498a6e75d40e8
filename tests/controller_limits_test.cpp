// Speed and workspace limits (src/controller/limits.hpp).
#include "controller/limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using ilogmr::controller::apply_limits;
using ilogmr::controller::Limits;

Limits box() {
  Limits l;
  l.max_speed = 0.5;
  l.workspace_min = {-1.0, 0.0};
  l.workspace_max = {1.0, 2.0};
  l.lookahead_s = 0.01;
  return l;
}

TEST(Limits, InsideAndSlowIsUnchanged) {
  const double hand[2] = {0.0, 1.0};
  double v[2] = {0.3, -0.2};
  const auto r = apply_limits(box(), hand, v);
  EXPECT_FALSE(r.clamped());
  EXPECT_DOUBLE_EQ(v[0], 0.3);
  EXPECT_DOUBLE_EQ(v[1], -0.2);
}

TEST(Limits, SpeedScaledKeepingDirection) {
  const double hand[2] = {0.0, 1.0};
  double v[2] = {3.0, 4.0};  // 5 m/s
  const auto r = apply_limits(box(), hand, v);
  EXPECT_TRUE(r.speed);
  EXPECT_FALSE(r.workspace);
  EXPECT_NEAR(std::hypot(v[0], v[1]), 0.5, 1e-12);
  EXPECT_NEAR(v[0] / v[1], 0.75, 1e-12);
}

TEST(Limits, OnTheBoundaryOutwardZeroedInwardAllowed) {
  const double hand[2] = {1.0, 2.0};  // upper-right corner
  double v[2] = {0.2, 0.3};
  auto r = apply_limits(box(), hand, v);
  EXPECT_TRUE(r.workspace);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_EQ(v[1], 0.0);
  double w[2] = {-0.2, 0.3};
  r = apply_limits(box(), hand, w);
  EXPECT_TRUE(r.workspace);
  EXPECT_DOUBLE_EQ(w[0], -0.2) << "moving back in is allowed";
  EXPECT_EQ(w[1], 0.0);
}

TEST(Limits, OutsideTheBoxOnlyMotionBackIn) {
  const double hand[2] = {-1.5, -0.5};  // beyond the lower-left corner
  double v[2] = {-0.1, 0.2};
  const auto r = apply_limits(box(), hand, v);
  EXPECT_TRUE(r.workspace);
  EXPECT_EQ(v[0], 0.0) << "further out on x is zeroed";
  EXPECT_DOUBLE_EQ(v[1], 0.2);
}

TEST(Limits, NearTheBoundaryReducedToReachIt) {
  const double hand[2] = {0.999, 1.0};
  double v[2] = {0.4, 0.0};  // would move 4 mm in 10 ms; only 1 mm of room
  const auto r = apply_limits(box(), hand, v);
  EXPECT_TRUE(r.workspace);
  EXPECT_NEAR(hand[0] + v[0] * 0.01, 1.0, 1e-12);
}

TEST(Limits, NonFiniteGivesZero) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double hand[2] = {0.0, 1.0};
  double v[2] = {nan, 0.1};
  auto r = apply_limits(box(), hand, v);
  EXPECT_TRUE(r.nonfinite);
  EXPECT_EQ(v[0], 0.0);
  EXPECT_EQ(v[1], 0.0);
  const double bad_hand[2] = {std::numeric_limits<double>::infinity(), 1.0};
  double w[2] = {0.1, 0.1};
  r = apply_limits(box(), bad_hand, w);
  EXPECT_TRUE(r.nonfinite);
  EXPECT_EQ(w[0], 0.0);
}

TEST(Limits, RandomCommandsNeverExceedSpeedOrLeaveTheBox) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(-1.2, 1.2), posy(-0.2, 2.2), vel(-5.0, 5.0);
  const Limits l = box();
  for (int i = 0; i < 20000; ++i) {
    const double hand[2] = {pos(rng), posy(rng)};
    double v[2] = {vel(rng), vel(rng)};
    const double v0[2] = {v[0], v[1]};
    const auto r = apply_limits(l, hand, v);
    EXPECT_LE(std::hypot(v[0], v[1]), l.max_speed + 1e-12);
    for (int k = 0; k < 2; ++k) {
      const double next = hand[k] + v[k] * l.lookahead_s;
      // A hand inside stays inside; a hand outside never moves further out.
      if (hand[k] >= l.workspace_min[k] && hand[k] <= l.workspace_max[k]) {
        EXPECT_GE(next, l.workspace_min[k] - 1e-12);
        EXPECT_LE(next, l.workspace_max[k] + 1e-12);
      } else if (hand[k] > l.workspace_max[k]) {
        EXPECT_LE(v[k], 0.0);
      } else {
        EXPECT_GE(v[k], 0.0);
      }
      EXPECT_LE(std::fabs(v[k]), std::fabs(v0[k]) + 1e-12) << "limits only ever reduce";
      EXPECT_TRUE(v[k] == 0.0 || std::signbit(v[k]) == std::signbit(v0[k])) << "never reverses";
    }
    EXPECT_EQ(r.clamped(), v[0] != v0[0] || v[1] != v0[1]);
  }
}

}  // namespace
