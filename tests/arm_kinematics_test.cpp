// Kinematics of the three-link arm against hand-computed geometry and finite differences.
#include "sim/arm_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace ilogmr::sim {
namespace {

constexpr auto& kL = scene::kLinkLengths;

// Points of the workspace box that the arm can reach (|p| <= reach - 2 cm), on a grid.
std::vector<Vec2> workspace_grid(int nx, int ny, double max_radius = kReach - 0.02) {
  std::vector<Vec2> pts;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double x = scene::kWorkspaceMin[0] + (scene::kWorkspaceMax[0] - scene::kWorkspaceMin[0]) * i / (nx - 1);
      const double y = scene::kWorkspaceMin[1] + (scene::kWorkspaceMax[1] - scene::kWorkspaceMin[1]) * j / (ny - 1);
      if (std::hypot(x, y) <= max_radius) pts.push_back({x, y});
    }
  }
  return pts;
}

TEST(ArmKinematics, ForwardKinematicsMatchesLinkGeometry) {
  // Straight up: hand at (0, reach).
  Vec2 h = forward_kinematics({kPi / 2, 0.0, 0.0});
  EXPECT_NEAR(h[0], 0.0, 1e-12);
  EXPECT_NEAR(h[1], kReach, 1e-12);
  // Right angles: first link along +x, second up, third along -x.
  h = forward_kinematics({0.0, kPi / 2, kPi / 2});
  EXPECT_NEAR(h[0], kL[0] - kL[2], 1e-12);
  EXPECT_NEAR(h[1], kL[1], 1e-12);
  // Each link's length is preserved and the joint positions chain.
  const Joints q{0.7, -1.1, -0.4};
  const auto p = joint_positions(q);
  EXPECT_DOUBLE_EQ(p[0][0], 0.0);
  EXPECT_DOUBLE_EQ(p[0][1], 0.0);
  double a = 0;
  for (int i = 0; i < kNumJoints; ++i) {
    a += q[i];
    EXPECT_NEAR(std::hypot(p[i + 1][0] - p[i][0], p[i + 1][1] - p[i][1]), kL[i], 1e-12);
    EXPECT_NEAR(std::atan2(p[i + 1][1] - p[i][1], p[i + 1][0] - p[i][0]), std::remainder(a, 2 * kPi), 1e-12);
  }
}

TEST(ArmKinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Joints q{u(rng), u(rng), u(rng)};
    const Jacobian j = jacobian(q);
    for (int i = 0; i < kNumJoints; ++i) {
      Joints qp = q, qm = q;
      const double h = 1e-6;
      qp[i] += h;
      qm[i] -= h;
      const Vec2 fp = forward_kinematics(qp), fm = forward_kinematics(qm);
      EXPECT_NEAR(j[0][i], (fp[0] - fm[0]) / (2 * h), 1e-7);
      EXPECT_NEAR(j[1][i], (fp[1] - fm[1]) / (2 * h), 1e-7);
    }
  }
}

TEST(ArmKinematics, MinSingularValueZeroWhenStretched) {
  EXPECT_NEAR(min_singular_value(jacobian({1.0, 0.0, 0.0})), 0.0, 1e-7);
  EXPECT_GT(min_singular_value(jacobian({1.0, -1.0, -1.0})), 0.1);
}

TEST(ArmKinematics, IkReachesEveryReachablePointOfTheWorkspaceWithinLimits) {
  const JointLimits lim;
  const auto pts = workspace_grid(31, 24);
  ASSERT_GT(pts.size(), 600u);
  for (const Vec2& p : pts) {
    const IkResult r = inverse_kinematics(p, lim);
    ASSERT_TRUE(r.ok) << p[0] << "," << p[1];
    EXPECT_FALSE(r.clamped);
    const Vec2 h = forward_kinematics(r.q);
    EXPECT_NEAR(h[0], p[0], 1e-9);
    EXPECT_NEAR(h[1], p[1], 1e-9);
    for (int i = 0; i < kNumJoints; ++i) {
      EXPECT_GE(r.q[i], lim.lower[i]);
      EXPECT_LE(r.q[i], lim.upper[i]);
    }
    // Elbow and wrist bent clockwise: one consistent configuration.
    EXPECT_LT(r.q[1], 0.0);
    EXPECT_LT(r.q[2], 0.0);
  }
}

TEST(ArmKinematics, IkPostureIsContinuousAcrossTheWorkspace) {
  // Neighbouring targets 2.5 cm apart get neighbouring postures: no elbow flips, no jumps.
  const JointLimits lim;
  const double step = 0.025;
  for (double y = scene::kWorkspaceMin[1]; y <= scene::kWorkspaceMax[1]; y += step) {
    Joints prev{};
    bool have = false;
    for (double x = scene::kWorkspaceMin[0]; x <= scene::kWorkspaceMax[0]; x += step) {
      if (std::hypot(x, y) > kReach - 0.02) {
        have = false;
        continue;
      }
      const IkResult r = inverse_kinematics({x, y}, lim);
      ASSERT_TRUE(r.ok);
      if (have) {
        for (int i = 0; i < kNumJoints; ++i) EXPECT_LT(std::abs(r.q[i] - prev[i]), 0.25) << x << "," << y;
      }
      prev = r.q;
      have = true;
    }
  }
}

TEST(ArmKinematics, IkClampsUnreachableTargets) {
  const JointLimits lim;
  // The workspace box's upper corners are 1.50 m from the base, beyond the 1.35 m reach.
  const IkResult r = inverse_kinematics(scene::kWorkspaceMax, lim);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.clamped);
  const Vec2 h = forward_kinematics(r.q);
  EXPECT_NEAR(std::hypot(h[0], h[1]), kReach - 0.005, 1e-9);
  // Same direction as the request.
  EXPECT_NEAR(std::atan2(h[1], h[0]), std::atan2(scene::kWorkspaceMax[1], scene::kWorkspaceMax[0]), 1e-9);
  EXPECT_FALSE(inverse_kinematics({std::nan(""), 0.5}, lim).ok);
}

TEST(ArmKinematics, DlsTracksTheCommandAwayFromSingularities) {
  const JointLimits lim;
  const DlsOptions opt;
  for (const Vec2& p : workspace_grid(11, 9, 1.2)) {
    const Joints q = inverse_kinematics(p, lim).q;
    for (const Vec2 v : {Vec2{0.3, 0.0}, Vec2{0.0, -0.3}, Vec2{-0.2, 0.2}}) {
      const DlsResult r = resolve_velocity(q, v, 0.01, lim, opt);
      const Jacobian j = jacobian(q);
      double vx = 0, vy = 0;
      for (int i = 0; i < kNumJoints; ++i) {
        vx += j[0][i] * r.qdot[i];
        vy += j[1][i] * r.qdot[i];
      }
      ASSERT_GT(r.sigma_min, opt.singular_threshold) << p[0] << "," << p[1];
      EXPECT_EQ(r.damping, 0.0);
      EXPECT_EQ(r.limited_joints, 0);
      EXPECT_NEAR(vx, v[0], 1e-9);
      EXPECT_NEAR(vy, v[1], 1e-9);
    }
  }
}

TEST(ArmKinematics, DlsZeroCommandGivesZeroJointSpeeds) {
  const JointLimits lim;
  const Joints q = inverse_kinematics({0.2, 0.9}, lim).q;
  const DlsResult r = resolve_velocity(q, {0.0, 0.0}, 0.01, lim, DlsOptions{});
  for (double w : r.qdot) EXPECT_EQ(w, 0.0);
}

TEST(ArmKinematics, DlsNullSpacePullsTowardThePreferredPosture) {
  // Moving back and forth, the redundant joint drifts toward the IK's posture.
  const JointLimits lim;
  const DlsOptions opt;
  const Vec2 p{0.1, 0.8};
  // A posture with the same hand position but the last link turned 0.4 rad from the optimum.
  Joints q{};
  {
    Joints best = inverse_kinematics(p, lim).q;
    const double phi = best[0] + best[1] + best[2] + 0.4;
    const double wx = p[0] - kL[2] * std::cos(phi), wy = p[1] - kL[2] * std::sin(phi);
    const double c2 = (wx * wx + wy * wy - kL[0] * kL[0] - kL[1] * kL[1]) / (2 * kL[0] * kL[1]);
    const double q1 = -std::acos(c2);
    const double q0 = std::atan2(wy, wx) - std::atan2(kL[1] * std::sin(q1), kL[0] + kL[1] * std::cos(q1));
    q = {q0 < lim.lower[0] ? q0 + 2 * kPi : q0, q1, std::remainder(phi - q0 - q1, 2 * kPi)};
    const Vec2 h = forward_kinematics(q);
    ASSERT_NEAR(h[0], p[0], 1e-9);
    ASSERT_NEAR(h[1], p[1], 1e-9);
  }
  const Joints target = inverse_kinematics(p, lim).q;
  auto dist = [&](const Joints& a) {
    double d = 0;
    for (int i = 0; i < kNumJoints; ++i) d += lim.posture_weight(i) * (a[i] - target[i]) * (a[i] - target[i]);
    return std::sqrt(d);
  };
  const double d0 = dist(q);
  const double dt = 0.01;
  for (int k = 0; k < 400; ++k) {
    const Vec2 v{(k / 50) % 2 == 0 ? 0.2 : -0.2, 0.0};
    const DlsResult r = resolve_velocity(q, v, dt, lim, opt);
    for (int i = 0; i < kNumJoints; ++i) q[i] += r.qdot[i] * dt;
  }
  EXPECT_LT(dist(q), 0.25 * d0);
}

TEST(ArmKinematics, DlsNearSingularityStaysFiniteAndBounded) {
  const JointLimits lim;
  const DlsOptions opt;
  for (double eps : {0.0, 1e-9, 1e-6, 1e-3, 1e-2}) {
    const Joints q{1.2, -eps, -eps};  // (almost) stretched: singular
    for (const Vec2 v : {Vec2{0.5, 0.0}, Vec2{0.0, 0.5}, Vec2{-0.4, -0.4}}) {
      const DlsResult r = resolve_velocity(q, v, 0.01, lim, opt);
      EXPECT_LT(r.sigma_min, opt.singular_threshold);
      EXPECT_GT(r.damping, 0.0);
      for (double w : r.qdot) {
        EXPECT_TRUE(std::isfinite(w));
        EXPECT_LE(std::abs(w), opt.max_joint_speed + 1e-12);
      }
    }
  }
}

TEST(ArmKinematics, DlsNeverDrivesAJointPastItsLimit) {
  const JointLimits lim;
  const DlsOptions opt;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uv(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // Postures at or next to a limit of some joint.
    Joints q = inverse_kinematics({0.3 * uv(rng), 0.75 + 0.3 * uv(rng)}, lim).q;
    const int j = trial % kNumJoints;
    q[j] = (trial / 3) % 2 == 0 ? lim.upper[j] - 1e-3 * std::abs(uv(rng)) : lim.lower[j] + 1e-3 * std::abs(uv(rng));
    const Vec2 v{uv(rng), uv(rng)};
    const double dt = 0.01;
    const DlsResult r = resolve_velocity(q, v, dt, lim, opt);
    for (int i = 0; i < kNumJoints; ++i) {
      ASSERT_TRUE(std::isfinite(r.qdot[i]));
      EXPECT_LE(q[i] + r.qdot[i] * dt, lim.upper[i] + 1e-12);
      EXPECT_GE(q[i] + r.qdot[i] * dt, lim.lower[i] - 1e-12);
    }
  }
}

TEST(ArmKinematics, DlsKeepsTrackingWithAJointAtItsLimit) {
  // The wrist at its upper limit: commands that would open it further are met by the other two
  // joints (re-solved without the wrist), so the hand still moves as commanded.
  const JointLimits lim;
  DlsOptions opt;
  opt.posture_gain = 0.0;  // no pull away from the limit: plain pseudo-inverse
  const Joints q{1.4, -1.3, lim.upper[2]};
  const Jacobian j = jacobian(q);
  int limited = 0;
  for (int d = 0; d < 16; ++d) {
    const Vec2 v{0.2 * std::cos(d * kPi / 8), 0.2 * std::sin(d * kPi / 8)};
    const DlsResult r = resolve_velocity(q, v, 0.01, lim, opt);
    EXPECT_LE(q[2] + r.qdot[2] * 0.01, lim.upper[2] + 1e-12);
    if (r.limited_joints > 0) {
      ++limited;
      EXPECT_EQ(r.qdot[2], 0.0);
    }
    EXPECT_NEAR(j[0][0] * r.qdot[0] + j[0][1] * r.qdot[1] + j[0][2] * r.qdot[2], v[0], 1e-9) << d;
    EXPECT_NEAR(j[1][0] * r.qdot[0] + j[1][1] * r.qdot[1] + j[1][2] * r.qdot[2], v[1], 1e-9) << d;
  }
  EXPECT_GT(limited, 0);
  EXPECT_LT(limited, 16);
}

TEST(ArmKinematics, OptionValidationNamesTheField) {
  DlsOptions d;
  d.max_damping = 0.0;
  try {
    d.validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_damping"), std::string::npos);
  }
  JointLimits l;
  l.preferred[1] = 1.0;  // above the upper limit
  EXPECT_THROW(l.validate(), std::invalid_argument);
  EXPECT_NO_THROW(JointLimits{}.validate());
}

}  // namespace
}  // namespace ilogmr::sim
