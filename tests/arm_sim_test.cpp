// The Box2D arm against its analytic kinematics and the behaviour the simulator promises.
#include "sim/arm_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace ilogmr::sim {
namespace {

std::vector<Vec2> workspace_grid(int nx, int ny, double max_radius) {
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

double dist(const Vec2& a, const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void expect_fk_consistent(const ArmSim& arm, double tol) {
  const Vec2 fk = forward_kinematics(arm.joint_angles());
  const Vec2 h = arm.hand();
  EXPECT_NEAR(h[0], fk[0], tol);
  EXPECT_NEAR(h[1], fk[1], tol);
}

TEST(ArmSim, BodiesMatchAnalyticForwardKinematics) {
  ArmSim arm;
  expect_fk_consistent(arm, 1e-5);
  EXPECT_NEAR(dist(arm.hand(), scene::kCenter), 0.0, 1e-5);
  // While moving: the Box2D hand stays where the analytic FK of the Box2D joint angles puts it,
  // and its velocity is J(q) qdot, q being the posture the step's velocities were solved at
  // (Box2D integrates positions after solving velocities; the lever arms turn by w dt during the
  // step, hence ~0.5 % of the speed, within 5 mm/s at these speeds).
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (int k = 0; k < 300; ++k) {
    const Vec2 v{u(rng), u(rng)};
    for (int s = 0; s < 4; ++s) arm.step(v);
    const Joints q_solved = arm.joint_angles();
    arm.step(v);
    expect_fk_consistent(arm, 1e-4);
    const Jacobian j = jacobian(q_solved);
    const Joints w = arm.joint_velocities();
    const Vec2 hv = arm.hand_velocity();
    EXPECT_NEAR(hv[0], j[0][0] * w[0] + j[0][1] * w[1] + j[0][2] * w[2], 5e-3);
    EXPECT_NEAR(hv[1], j[1][0] * w[0] + j[1][1] * w[1] + j[1][2] * w[2], 5e-3);
    if (dist(arm.hand(), scene::kCenter) > 0.3) arm.reset(arm.object(), scene::kCenter);
  }
}

TEST(ArmSim, ResetPlacesTheHandAtStartAcrossTheWorkspace) {
  ArmSim arm;
  const auto pts = workspace_grid(31, 24, kReach - 0.02);
  ASSERT_GT(pts.size(), 600u);
  const Vec2 object{0.3, 0.45};
  for (const Vec2& p : pts) {
    arm.step({0.1, -0.1});  // some motion before each reset
    const ResetReport r = arm.reset(object, p);
    ASSERT_TRUE(r.ok);
    EXPECT_FALSE(r.clamped);
    EXPECT_LT(dist(arm.hand(), p), 1e-3) << p[0] << "," << p[1];
    EXPECT_LT(dist(r.hand, p), 1e-3);
    EXPECT_EQ(arm.start(), p);
    EXPECT_EQ(arm.object(), object);
    EXPECT_EQ(arm.hand_velocity()[0], 0.0);
    EXPECT_EQ(arm.hand_velocity()[1], 0.0);
    for (double w : arm.joint_velocities()) EXPECT_EQ(w, 0.0);
    const Joints q = arm.joint_angles();
    EXPECT_LT(q[1], 0.0);  // the consistent (clockwise) elbow
  }
}

TEST(ArmSim, ResetClampsUnreachableStart) {
  ArmSim arm;
  const ResetReport r = arm.reset({0.0, 1.0}, {0.75, 1.30});  // 1.50 m from the base
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.clamped);
  EXPECT_NEAR(std::hypot(arm.hand()[0], arm.hand()[1]), kReach - 0.005, 1e-4);
  const Vec2 before = arm.hand();
  EXPECT_FALSE(arm.reset({0.0, 1.0}, {std::nan(""), 0.5}).ok);
  EXPECT_EQ(arm.hand(), before);  // a failed reset leaves the arm alone
}

TEST(ArmSim, ConstantCommandMovesTheHandAtThatVelocityAcrossTheWorkspace) {
  ArmSim arm;
  const double speed = 0.25;  // [m/s]
  const int steps = 20;       // 0.2 s -> 5 cm
  const double t = steps * arm.options().dt;
  int cases = 0;
  for (const Vec2& p : workspace_grid(13, 10, 1.22)) {
    for (int d = 0; d < 8; ++d) {
      const double a = d * kPi / 4;
      const Vec2 v{speed * std::cos(a), speed * std::sin(a)};
      arm.reset({0.0, 1.0}, p);
      const Vec2 h0 = arm.hand();
      double worst_v = 0.0;
      for (int k = 0; k < steps; ++k) {
        arm.step(v);
        const Vec2 hv = arm.hand_velocity();
        worst_v = std::max(worst_v, dist(hv, v));
      }
      const Vec2 h1 = arm.hand();
      const Vec2 expect{h0[0] + v[0] * t, h0[1] + v[1] * t};
      // Within 2 mm of the straight line (4 % of the 5 cm travelled), velocity within 5 %.
      EXPECT_LT(dist(h1, expect), 2e-3) << "start " << p[0] << "," << p[1] << " dir " << d;
      EXPECT_LT(worst_v, 0.05 * speed) << "start " << p[0] << "," << p[1] << " dir " << d;
      ++cases;
    }
  }
  EXPECT_GT(cases, 500);
}

TEST(ArmSim, LongStraightLineStaysOnTheLine) {
  // 0.5 m across the central region at 0.3 m/s: the open-loop drift stays small.
  ArmSim arm;
  arm.reset({0.0, 1.0}, {-0.25, 0.6});
  const Vec2 v{0.3, 0.15};
  const Vec2 h0 = arm.hand();
  const int steps = 167;
  for (int k = 0; k < steps; ++k) arm.step(v);
  const double t = steps * arm.options().dt;
  EXPECT_LT(dist(arm.hand(), {h0[0] + v[0] * t, h0[1] + v[1] * t}), 5e-3);
}

TEST(ArmSim, ZeroCommandHoldsStill) {
  ArmSim arm;
  arm.reset({0.0, 1.0}, {0.2, 0.9});
  for (int k = 0; k < 50; ++k) arm.step({-0.3, 0.1});  // moving, then stop
  arm.step({0.0, 0.0});
  const Vec2 h = arm.hand();
  const Joints q = arm.joint_angles();
  for (int k = 0; k < 500; ++k) arm.step({0.0, 0.0});
  EXPECT_LT(dist(arm.hand(), h), 1e-5);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_NEAR(arm.joint_angles()[i], q[i], 1e-5);
    EXPECT_NEAR(arm.joint_velocities()[i], 0.0, 1e-6);
  }
  EXPECT_LT(std::hypot(arm.hand_velocity()[0], arm.hand_velocity()[1]), 1e-6);
}

TEST(ArmSim, JointLimitsAreRespectedUnderAnyCommand) {
  ArmSim arm;
  const JointLimits& lim = arm.options().limits;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int limited = 0;
  // Random walks plus long pushes toward the base and out of the workspace.
  for (int episode = 0; episode < 20; ++episode) {
    arm.reset({0.0, 1.0}, {0.3 * u(rng), 0.75 + 0.3 * u(rng)});
    const Vec2 push{0.8 * u(rng), 0.8 * u(rng)};
    for (int k = 0; k < 400; ++k) {
      const Vec2 v = (k / 100) % 2 == 0 ? push : Vec2{0.6 * u(rng), 0.6 * u(rng)};
      const StepReport r = arm.step(v);
      limited += r.limited_joints;
      const Joints q = arm.joint_angles();
      for (int i = 0; i < kNumJoints; ++i) {
        ASSERT_TRUE(std::isfinite(q[i]));
        ASSERT_GE(q[i], lim.lower[i] - 0.01) << "joint " << i << " episode " << episode << " step " << k;
        ASSERT_LE(q[i], lim.upper[i] + 0.01) << "joint " << i << " episode " << episode << " step " << k;
      }
    }
  }
  EXPECT_GT(limited, 0) << "the pushes should have reached some limit";
}

TEST(ArmSim, DrivingIntoTheSingularityStaysFinite) {
  ArmSim arm;
  arm.reset({0.0, 1.0}, {0.2, 1.0});
  // Straight out of reach for 3 s at 0.5 m/s: the arm stretches toward singularity.
  const Vec2 out{0.5 * 0.2 / std::hypot(0.2, 1.0), 0.5 * 1.0 / std::hypot(0.2, 1.0)};
  double min_sigma = 1e9;
  for (int k = 0; k < 300; ++k) {
    const StepReport r = arm.step(out);
    min_sigma = std::min(min_sigma, r.sigma_min);
    const Vec2 h = arm.hand();
    ASSERT_TRUE(std::isfinite(h[0]) && std::isfinite(h[1]));
    for (double w : arm.joint_velocities()) {
      ASSERT_TRUE(std::isfinite(w));
      ASSERT_LE(std::abs(w), arm.options().dls.max_joint_speed + 0.5);
    }
    ASSERT_LE(std::hypot(h[0], h[1]), kReach + 1e-3);
  }
  EXPECT_LT(min_sigma, arm.options().dls.singular_threshold) << "should have come near the singularity";
  EXPECT_GT(std::hypot(arm.hand()[0], arm.hand()[1]), kReach - 0.02);
  // And it comes back out when told to.
  const double r0 = std::hypot(arm.hand()[0], arm.hand()[1]);
  for (int k = 0; k < 100; ++k) arm.step({-out[0], -out[1]});
  EXPECT_LT(std::hypot(arm.hand()[0], arm.hand()[1]), r0 - 0.2);
}

TEST(ArmSim, NonFiniteAndExcessiveCommandsAreHandled) {
  ArmSim arm;
  const Vec2 h = arm.hand();
  StepReport r = arm.step({std::nan(""), 0.1});
  EXPECT_TRUE(r.command_rejected);
  r = arm.step({0.1, INFINITY});
  EXPECT_TRUE(r.command_rejected);
  EXPECT_LT(dist(arm.hand(), h), 1e-6);
  r = arm.step({5.0, 0.0});
  EXPECT_TRUE(r.hand_speed_clamped);
  EXPECT_NEAR(arm.hand_velocity()[0], arm.options().max_hand_speed, 0.1 * arm.options().max_hand_speed);
}

TEST(ArmSim, SameResetAndCommandsGiveTheSameTrajectory) {
  ArmSim a, b;
  for (int k = 0; k < 37; ++k) a.step({0.2, 0.0});  // different histories
  a.reset({0.3, 1.05}, {0.05, 0.7});
  b.reset({0.3, 1.05}, {0.05, 0.7});
  for (int k = 0; k < 500; ++k) {
    const Vec2 v{0.3 * std::sin(0.03 * k), 0.3 * std::cos(0.05 * k)};
    a.step(v);
    b.step(v);
  }
  EXPECT_EQ(a.hand(), b.hand());
  EXPECT_EQ(a.joint_angles(), b.joint_angles());
}

TEST(ArmSim, OptionValidation) {
  ArmSimOptions o;
  o.dt = 0.0;
  EXPECT_THROW(ArmSim{o}, std::invalid_argument);
  o = ArmSimOptions{};
  o.max_hand_speed = -1;
  EXPECT_THROW(ArmSim{o}, std::invalid_argument);
}

}  // namespace
}  // namespace ilogmr::sim
