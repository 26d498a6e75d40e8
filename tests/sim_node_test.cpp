// The simulator node over memq:// in-process. LCM 1.3.1's memq delivers only within one
// lcm::LCM instance (a second memq:// instance gets nothing), so the node and the test's peer
// share one instance; the peer's handlers run inside the node's handle() calls.
#include "sim/sim_node.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

#include "protocol/channels.hpp"

namespace ilogmr::sim {
namespace {

namespace ch = ilogmr::channels;

// A peer on the node's LCM instance: records every state and reacts to it.
class Peer {
 public:
  explicit Peer(lcm::LCM& lcm) : lcm_(lcm) {
    states.reserve(10000);
    sub_ = lcm_.subscribe(ch::kState, &Peer::on_state, this);
  }
  ~Peer() { lcm_.unsubscribe(sub_); }

  void command(std::int64_t seq, const Vec2& v) {
    velocity_command_t c{};
    c.utime = 0;
    c.state_seq = seq;
    c.velocity[0] = v[0];
    c.velocity[1] = v[1];
    c.flags = velocity_command_t::FLAG_VALID;
    lcm_.publish(ch::kCommand, &c);
  }
  void reset(const Vec2& object, const Vec2& start) {
    scene_reset_t r{};
    r.object[0] = object[0];
    r.object[1] = object[1];
    r.start[0] = start[0];
    r.start[1] = start[1];
    lcm_.publish(ch::kReset, &r);
  }
  void raw(const char* channel, const void* data, unsigned n) { lcm_.publish(channel, data, n); }

  std::vector<arm_state_t> states;
  std::function<void(const arm_state_t&)> react;
  int bad_states = 0;

 private:
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    arm_state_t s{};
    if (!decode_exact(rbuf->data, rbuf->data_size, s)) {
      ++bad_states;
      return;
    }
    states.push_back(s);
    if (react) react(s);
  }
  lcm::LCM& lcm_;
  lcm::Subscription* sub_ = nullptr;
};

SimNodeOptions lockstep_options(std::int64_t steps) {
  SimNodeOptions o;
  o.lockstep = true;
  o.max_steps = steps;
  o.quiet = true;
  o.start = {0.0, 0.75};
  o.object = {0.3, 1.05};
  return o;
}

double dist(const double a[2], const Vec2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

// The node publishes its last state just before run() returns; on memq it is delivered by the
// next handle() on the instance.
void drain(lcm::LCM& lcm) {
  while (lcm.handleTimeout(0) > 0) {
  }
}

TEST(SimNode, MemqDeliversOnlyWithinOneInstance) {
  // The premise of this file's set-up, checked against the installed LCM.
  lcm::LCM a("memq://"), b("memq://");
  ASSERT_TRUE(a.good() && b.good());
  Peer pa(a), pb(b);
  arm_state_t s{};
  a.publish(ch::kState, &s);
  a.handleTimeout(50);
  b.handleTimeout(50);
  EXPECT_EQ(pa.states.size(), 1u);
  EXPECT_EQ(pb.states.size(), 0u);
}

TEST(SimNode, LockstepAppliesEachCommandToItsState) {
  lcm::LCM lcm("memq://");
  Peer peer(lcm);
  const Vec2 v{0.1, 0.05};
  peer.react = [&](const arm_state_t& s) { peer.command(s.seq, v); };
  SimNode node(lcm, lockstep_options(100));
  std::atomic<bool> stop{false};
  node.run(stop);
  drain(lcm);  // counters below include the messages answering the last state
  const SimNodeCounters& c = node.counters();

  ASSERT_EQ(peer.states.size(), 101u);
  EXPECT_EQ(c.steps, 100);
  EXPECT_EQ(c.commands_applied, 100);
  EXPECT_EQ(c.lockstep_timeouts, 0);
  EXPECT_EQ(c.rejected(), 0);
  for (size_t k = 0; k < peer.states.size(); ++k) {
    const arm_state_t& s = peer.states[k];
    EXPECT_EQ(s.seq, static_cast<std::int64_t>(k));
    EXPECT_EQ(s.utime, static_cast<std::int64_t>(k) * 10000);
    EXPECT_EQ(s.episode_id, 0);
    EXPECT_EQ(s.num_joints, 3);
    EXPECT_EQ(s.object[0], 0.3);
    EXPECT_EQ(s.start[1], 0.75);
    EXPECT_NEAR(forward_kinematics({s.joint_angle[0], s.joint_angle[1], s.joint_angle[2]})[0], s.hand[0], 1e-4);
    if (k > 0) {
      // Each step moves the hand by v * dt and reports v.
      const arm_state_t& p = peer.states[k - 1];
      EXPECT_NEAR(s.hand[0] - p.hand[0], v[0] * 0.01, 1e-4);
      EXPECT_NEAR(s.hand[1] - p.hand[1], v[1] * 0.01, 1e-4);
      EXPECT_NEAR(s.hand_velocity[0], v[0], 5e-3);
      EXPECT_NEAR(s.hand_velocity[1], v[1], 5e-3);
    }
  }
  const arm_state_t& first = peer.states.front();
  const arm_state_t& last = peer.states.back();
  EXPECT_LT(dist(first.hand, {0.0, 0.75}), 1e-3);
  EXPECT_LT(std::hypot(last.hand[0] - first.hand[0] - v[0], last.hand[1] - first.hand[1] - v[1]), 2e-3);
}

TEST(SimNode, LockstepIsDeterministic) {
  auto run_once = [] {
    lcm::LCM lcm("memq://");
    Peer peer(lcm);
    peer.react = [&](const arm_state_t& s) {
      const double t = s.utime * 1e-6;
      peer.command(s.seq, {0.3 * std::cos(2.0 * t), 0.2 * std::sin(3.0 * t)});
    };
    SimNode node(lcm, lockstep_options(300));
    std::atomic<bool> stop{false};
    node.run(stop);
    drain(lcm);
    return peer.states;
  };
  const auto a = run_once();
  const auto b = run_once();
  ASSERT_EQ(a.size(), 301u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].hand[0], b[k].hand[0]) << k;
    ASSERT_EQ(a[k].hand[1], b[k].hand[1]) << k;
    ASSERT_EQ(a[k].joint_angle[2], b[k].joint_angle[2]) << k;
  }
}

TEST(SimNode, LockstepWithoutMatchingCommandTimesOutAndHolds) {
  lcm::LCM lcm("memq://");
  Peer peer(lcm);
  // Answers stamped with the wrong sequence number are not this state's command.
  peer.react = [&](const arm_state_t& s) { peer.command(s.seq - 1, {0.3, 0.0}); };
  SimNodeOptions o = lockstep_options(20);
  o.lockstep_timeout_ms = 5;
  SimNode node(lcm, o);
  std::atomic<bool> stop{false};
  node.run(stop);
  drain(lcm);  // counters below include the messages answering the last state
  const SimNodeCounters& c = node.counters();
  ASSERT_EQ(peer.states.size(), 21u);
  EXPECT_EQ(c.lockstep_timeouts, 20);
  EXPECT_EQ(c.commands_applied, 0);
  EXPECT_EQ(c.stale_commands, 21);
  for (const auto& s : peer.states) {
    EXPECT_NEAR(s.hand[0], peer.states[0].hand[0], 1e-6);
    EXPECT_NEAR(s.hand[1], peer.states[0].hand[1], 1e-6);
  }
}

TEST(SimNode, LockstepResetShowsInTheNextState) {
  lcm::LCM lcm("memq://");
  Peer peer(lcm);
  const Vec2 new_object{-0.3, 0.45}, new_start{0.05, 0.8};
  peer.react = [&](const arm_state_t& s) {
    if (s.seq == 20) {
      peer.reset(new_object, new_start);
      peer.command(s.seq, {0.5, 0.5});  // answers a pre-reset state: must not move the new scene
    } else {
      peer.command(s.seq, {0.2, 0.0});
    }
  };
  SimNode node(lcm, lockstep_options(40));
  std::atomic<bool> stop{false};
  node.run(stop);
  drain(lcm);  // counters below include the messages answering the last state
  const SimNodeCounters& c = node.counters();
  ASSERT_EQ(peer.states.size(), 41u);
  EXPECT_EQ(c.resets, 1);
  EXPECT_EQ(c.steps, 39);
  const arm_state_t& s = peer.states[21];
  EXPECT_EQ(s.episode_id, 1);
  EXPECT_EQ(peer.states[20].episode_id, 0);
  EXPECT_GT(s.utime, peer.states[20].utime);
  EXPECT_LT(dist(s.hand, new_start), 1e-3);
  EXPECT_EQ(s.start[0], new_start[0]);
  EXPECT_EQ(s.object[1], new_object[1]);
  EXPECT_NEAR(s.hand_velocity[0], 0.0, 1e-9);
  // And the new episode then follows the commands again.
  EXPECT_NEAR(peer.states[40].hand[0] - s.hand[0], 0.2 * 19 * 0.01, 1e-3);
  for (size_t k = 21; k < peer.states.size(); ++k) EXPECT_EQ(peer.states[k].episode_id, 1);
}

TEST(SimNode, BadMessagesAreCountedAndIgnored) {
  lcm::LCM lcm("memq://");
  Peer peer(lcm);
  velocity_command_t good{};
  EncodeBuffer<256> buf;
  std::vector<std::uint8_t> longer;
  peer.react = [&](const arm_state_t& s) {
    const char garbage[] = "not an lcm message at all";
    peer.raw(ch::kCommand, garbage, sizeof garbage);
    good.state_seq = s.seq;
    good.velocity[0] = 0.4;
    ASSERT_TRUE(buf.encode(good));
    peer.raw(ch::kCommand, buf.data(), buf.size() - 1);  // truncated
    longer.assign(buf.data(), buf.data() + buf.size());
    longer.push_back(0);
    peer.raw(ch::kCommand, longer.data(), static_cast<unsigned>(longer.size()));  // trailing byte
    peer.command(s.seq, {std::nan(""), 0.1});
    peer.command(s.seq, {0.1, INFINITY});
    peer.raw(ch::kReset, garbage, sizeof garbage);
    peer.reset({0.0, std::nan("")}, {0.0, 0.8});
    peer.raw(ch::kCommand, buf.data(), 0);  // empty
    peer.command(s.seq, {0.0, 0.0});        // the only valid command: hold
  };
  SimNode node(lcm, lockstep_options(30));
  std::atomic<bool> stop{false};
  node.run(stop);
  drain(lcm);  // counters below include the messages answering the last state
  const SimNodeCounters& c = node.counters();
  ASSERT_EQ(peer.states.size(), 31u);
  EXPECT_EQ(c.bad_command_decode, 4 * 31);
  EXPECT_EQ(c.bad_command_value, 2 * 31);
  EXPECT_EQ(c.bad_reset_decode, 31);
  EXPECT_EQ(c.bad_reset_value, 31);
  EXPECT_EQ(c.resets, 0);
  EXPECT_EQ(c.commands_applied, 30);
  EXPECT_EQ(c.lockstep_timeouts, 0);
  for (const auto& s : peer.states) {
    EXPECT_EQ(s.episode_id, 0);
    EXPECT_NEAR(s.hand[0], peer.states[0].hand[0], 1e-6);
    EXPECT_NEAR(s.hand[1], peer.states[0].hand[1], 1e-6);
  }
  EXPECT_NE(node.summary().find("rejected 248"), std::string::npos) << node.summary();
}

TEST(SimNode, RealTimeHoldsStillWhenCommandsStop) {
  lcm::LCM lcm("memq://");
  Peer peer(lcm);
  peer.react = [&](const arm_state_t& s) {
    if (s.seq < 20) peer.command(s.seq, {0.2, 0.0});
  };
  SimNodeOptions o;
  o.quiet = true;
  o.rate_hz = 100;
  o.command_timeout_ms = 50;
  o.max_steps = 70;
  SimNode node(lcm, o);
  std::atomic<bool> stop{false};
  node.run(stop);
  drain(lcm);  // counters below include the messages answering the last state
  const SimNodeCounters& c = node.counters();
  ASSERT_EQ(peer.states.size(), 71u);
  EXPECT_GT(peer.states[20].hand[0] - peer.states[0].hand[0], 0.02);  // it moved while commanded
  EXPECT_GT(c.command_timeouts, 0);
  // The last command is 50 ms = 5 steps stale at step ~26; from step 50 on the hand is still.
  for (size_t k = 50; k < peer.states.size(); ++k) {
    EXPECT_NEAR(peer.states[k].hand[0], peer.states[50].hand[0], 1e-6) << k;
    EXPECT_NEAR(peer.states[k].hand_velocity[0], 0.0, 1e-6) << k;
  }
  // Sim time follows the step count, not the wall clock.
  EXPECT_EQ(peer.states.back().utime, 700000);
}

TEST(SimNode, StopsPromptlyFromAnotherThread) {
  lcm::LCM lcm("memq://");
  SimNodeOptions o;
  o.quiet = true;
  o.lockstep = true;
  o.lockstep_timeout_ms = 100000;  // nobody answers: only the stop flag can end the wait
  SimNode node(lcm, o);
  std::atomic<bool> stop{false};
  std::atomic<bool> published{false};  // set on the node's thread, which handles its own state too
  lcm.subscribeFunction(
      ilogmr::channels::kState, +[](const lcm::ReceiveBuffer*, const std::string&, std::atomic<bool>* f) { *f = true; },
      &published);
  SimNodeCounters c;
  std::thread t([&] { c = node.run(stop); });
  // Stopped once it waits for the answer to its first state (a ceiling of 60 s, for a hung node).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!published && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stop.store(true);
  t.join();
  EXPECT_EQ(c.published, 1);
  EXPECT_EQ(c.steps, 0);
  EXPECT_LT(c.wall_s, 10.0);  // generous: the wait is sliced in 20 ms pieces
}

TEST(SimNode, InvalidOptionsThrow) {
  lcm::LCM lcm("memq://");
  SimNodeOptions o;
  o.rate_hz = 0;
  EXPECT_THROW(SimNode(lcm, o), std::invalid_argument);
  o = SimNodeOptions{};
  o.start = {std::nan(""), 0.0};
  EXPECT_THROW(SimNode(lcm, o), std::invalid_argument);
}

}  // namespace
}  // namespace ilogmr::sim
