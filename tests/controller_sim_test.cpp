// The controller and the Box2D simulator in one process over one shared memq:// instance, in
// lockstep: the simulator's run() owns handle(), the controller's callbacks run on its thread,
// the controller publishes from its own I/O thread. The reproduction must reach the object of
// the demonstrations, every state must be answered once and in order, and no tick allocates.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "controller/alloc_counter.hpp"
#include "controller/control_loop.hpp"
#include "controller_test_util.hpp"
#include "sim/sim_node.hpp"

namespace {

using ilogmr::velocity_command_t;
using ilogmr::controller::Controller;
using ilogmr::controller::ControllerConfig;
using namespace std::chrono_literals;

TEST(ControllerWithSim, LockstepReproductionReachesTheObject) {
  const auto object = ilogmr::scene::region_center(ilogmr::scene::Region::kUpperLeft);
  const auto start = ilogmr::scene::kCenter;
  // Demonstrations from around the start to around the object.
  std::vector<ilogmr::controller::Demo> demos;
  for (int i = 0; i < 12; ++i) {
    const double dx = 0.02 * ((i % 4) - 1.5), dy = 0.02 * ((i / 4) - 1.0);
    demos.push_back(ctltest::reach_demo(i + 1, {start[0] + dx, start[1] + dy}, {object[0] - dy, object[1] + dx}, 250));
  }

  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  ctltest::Collector out(lcm);

  ilogmr::sim::SimNodeOptions sim_opt;
  sim_opt.lockstep = true;
  sim_opt.rate_hz = 100.0;
  sim_opt.lockstep_timeout_ms = 2000;  // a timeout would step with zero and break the lockstep count
  sim_opt.max_steps = 300;
  sim_opt.object = object;
  sim_opt.start = start;
  sim_opt.quiet = true;
  ilogmr::sim::SimNode sim(lcm, sim_opt);

  ControllerConfig cfg;
  cfg.url = "memq://";
  cfg.lockstep = true;
  cfg.watchdog_ms = 3000;
  cfg.initial_mode = ilogmr::controller_mode_t::REPRODUCE;
  Controller ctl(cfg, demos);  // the paper's N = 200, M = 2, three framings
  const auto allocations_before = ilogmr::controller::alloc::tick_allocations();
  ctl.start(lcm, /*handle_input=*/false);  // the simulator's run() calls handle()

  std::atomic<bool> stop{false};
  const auto counters = sim.run(stop);  // returns after max_steps
  ctl.stop();

  const auto hand = sim.arm().hand();
  const double d0 = std::hypot(start[0] - object[0], start[1] - object[1]);
  const double d1 = std::hypot(hand[0] - object[0], hand[1] - object[1]);
  std::printf("hand %.3f %.3f, object %.3f %.3f: distance %.3f -> %.3f m; %s\n", hand[0], hand[1], object[0], object[1],
              d0, d1, sim.summary().c_str());
  EXPECT_EQ(counters.lockstep_timeouts, 0);
  EXPECT_EQ(counters.commands_applied, 300);
  EXPECT_LT(d1, 0.3 * d0) << "the reproduction moves the hand to the object";

  const auto commands = out.commands();
  std::int64_t expected_seq = 0;
  for (const auto& c : commands) {
    if (c.flags & velocity_command_t::FLAG_SHUTDOWN) continue;
    ASSERT_TRUE(c.flags & velocity_command_t::FLAG_VALID) << "flags " << c.flags << " at " << c.state_seq;
    EXPECT_EQ(c.state_seq, expected_seq) << "lockstep answers every state once, in order";
    ++expected_seq;
  }
  EXPECT_GE(expected_seq, 300);
  const auto s = ctl.summary();
  std::printf("%s\n", s.to_string().c_str());
  EXPECT_EQ(s.tick_allocations - allocations_before, 0);
  EXPECT_EQ(
      s.io.rejected[0] + s.io.rejected[1] + s.io.rejected[2] + s.io.rejected[3] + s.io.rejected[4] + s.io.rejected[5],
      0);
}

}  // namespace
