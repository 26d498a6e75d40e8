// The 3-D kinematic hand of ilogmr-sim3d (sim/hand3d_sim.hpp): follows commands, holds the speed
// limit (direction kept), stays in the workspace box, zeroes non-finite commands, resets.
#include "sim/hand3d_sim.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using ilogmr::sim::Hand3dSim;

TEST(Hand3dSim, FollowsCommandsWithinTheSpeedLimitAndTheBox) {
  Hand3dSim sim(0.01, 0.5);
  sim.reset({0.0, 0.0, 0.6}, {0.3, 0.3, 0.1});
  EXPECT_FALSE(sim.step({0.1, -0.2, 0.05}));
  EXPECT_NEAR(sim.state().hand[0], 0.001, 1e-15);
  EXPECT_NEAR(sim.state().hand[1], -0.002, 1e-15);
  EXPECT_NEAR(sim.state().hand[2], 0.6005, 1e-15);
  EXPECT_TRUE(sim.step({3.0, 0.0, 4.0})) << "5 m/s is clamped to 0.5";
  EXPECT_NEAR(sim.state().velocity[0], 0.3, 1e-12);
  EXPECT_NEAR(sim.state().velocity[2], 0.4, 1e-12);
  for (int i = 0; i < 1000; ++i) sim.step({0.0, 0.0, -0.5});
  EXPECT_EQ(sim.state().hand[2], ilogmr::scene3d::kWorkspaceMin[2]) << "held on the box's floor";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto before = sim.state().hand;
  EXPECT_TRUE(sim.step({nan, 0.0, 0.0}));
  EXPECT_EQ(sim.state().hand, before);
  sim.reset({0.1, 0.2, 0.3}, {-0.4, 0.3, 0.1});
  EXPECT_EQ(sim.state().hand, (ilogmr::sim::Vec3{0.1, 0.2, 0.3}));
  EXPECT_EQ(sim.state().object, (ilogmr::sim::Vec3{-0.4, 0.3, 0.1}));
  EXPECT_EQ(sim.state().velocity, (ilogmr::sim::Vec3{0.0, 0.0, 0.0}));
}

}  // namespace
