// The simulator's LCM node: publishes ilogmr::arm_state_t on channels::kState every step, applies
// ilogmr::velocity_command_t from channels::kCommand and ilogmr::scene_reset_t from
// channels::kReset. Two clocks:
//  - real time: steps at rate_hz on absolute deadlines (next += period), serving LCM while it
//    waits; the latest valid command is applied, or zero when it is older than command_timeout_ms.
//  - lockstep: publishes state k, then waits for a command with state_seq == k (or a reset, or
//    lockstep_timeout_ms of wall time, after which the command counts as zero), then steps. It runs
//    as fast as the peers answer and is deterministic given the commands.
// A reset received while waiting replaces the next step: the next state published shows the new
// scene (hand at start, episode_id + 1). Commands answering a state from before the last reset
// are ignored (counted as stale).
//
// Threading: run() owns the LCM instance's handle() while it runs (it calls it from the calling
// thread); other subscribers on the same instance are dispatched from that thread too.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/scene_reset_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/lcm_codec.hpp"
#include "sim/arm_sim.hpp"

namespace ilogmr::sim {

//! Configuration of the node.
struct SimNodeOptions {
  double rate_hz = 100.0;         //!< [Hz] step rate; the physics dt is 1 / rate_hz
  bool lockstep = false;          //!< step only when the state's command arrives (or timeout)
  int lockstep_timeout_ms = 200;  //!< [ms] wall time to wait for a command in lockstep
  int command_timeout_ms = 100;   //!< [ms] real time: an older command counts as zero
  std::int64_t max_steps = 0;     //!< [-] stop after this many steps (0: until stopped)
  Vec2 object = scene::region_center(scene::Region::kUpperLeft);  //!< [m] initial object
  Vec2 start = scene::kCenter;                                    //!< [m] initial hand start
  double progress_period_s = 5.0;                                 //!< [s] wall time between progress lines (0: none)
  bool quiet = false;                                             //!< no progress lines
  ArmSimOptions arm;                                              //!< arm model (its dt is overwritten by 1 / rate_hz)
  //! Throws std::invalid_argument naming the field and the broken constraint.
  void validate() const;
};

//! What the node did; every rejected message is counted by reason.
struct SimNodeCounters {
  std::int64_t steps = 0;               //!< [-] physics steps taken (resets excluded)
  std::int64_t published = 0;           //!< [-] states published
  std::int64_t publish_failures = 0;    //!< [-] encode or publish errors
  std::int64_t commands_received = 0;   //!< [-] commands decoded and accepted
  std::int64_t commands_applied = 0;    //!< [-] steps driven by a received command
  std::int64_t resets = 0;              //!< [-] resets applied
  std::int64_t resets_clamped = 0;      //!< [-] resets whose start was unreachable and moved
  std::int64_t bad_command_decode = 0;  //!< [-] commands that did not decode exactly
  std::int64_t bad_command_value = 0;   //!< [-] commands with NaN/Inf fields
  std::int64_t stale_commands = 0;      //!< [-] commands answering a pre-reset or unknown state
  std::int64_t bad_reset_decode = 0;    //!< [-] resets that did not decode exactly
  std::int64_t bad_reset_value = 0;     //!< [-] resets with NaN/Inf fields
  std::int64_t command_timeouts = 0;    //!< [-] steps held still because no fresh command
  std::int64_t lockstep_timeouts = 0;   //!< [-] lockstep waits that expired
  std::int64_t overruns = 0;            //!< [-] real time: deadlines missed
  std::int64_t clamped_steps = 0;       //!< [-] steps with a speed scaled down or a joint at a limit
  double wall_s = 0.0;                  //!< [s] wall time spent in run()
  //! Rejected messages of all kinds.
  std::int64_t rejected() const {
    return bad_command_decode + bad_command_value + stale_commands + bad_reset_decode + bad_reset_value;
  }
};

//! The simulator's LCM loop around an ArmSim.
class SimNode {
 public:
  //! Subscribes to the command and reset channels on lcm (which must outlive the node).
  //! Throws if the options are invalid or lcm is not good().
  SimNode(lcm::LCM& lcm, const SimNodeOptions& options);
  ~SimNode();
  SimNode(const SimNode&) = delete;
  SimNode& operator=(const SimNode&) = delete;

  //! Runs until `stop` becomes true or max_steps steps are done; returns the counters.
  //! Checks `stop` at least every 20 ms.
  SimNodeCounters run(const std::atomic<bool>& stop);
  //! Counters so far (call from the thread that runs run(), or after it returned).
  const SimNodeCounters& counters() const { return counters_; }
  //! The arm (for inspection after run()).
  const ArmSim& arm() const { return arm_; }
  //! One line summarising the counters, for the exit report.
  std::string summary() const;

 private:
  using Clock = std::chrono::steady_clock;

  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_reset(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  // Serves LCM until `deadline`, or until a reset is pending or (lockstep) the awaited command is
  // in, or stop. True if it returned early because of one of those.
  bool serve_until(Clock::time_point deadline, const std::atomic<bool>& stop, bool wait_for_command);
  void publish_state();
  void apply_reset();
  void advance(const Vec2& v, bool from_command);
  void progress(Clock::time_point now);

  lcm::LCM& lcm_;
  SimNodeOptions options_;
  ArmSim arm_;
  lcm::Subscription* command_sub_ = nullptr;
  lcm::Subscription* reset_sub_ = nullptr;
  std::string state_channel_;

  // Preallocated messages and encode buffer.
  ilogmr::arm_state_t state_{};
  ilogmr::velocity_command_t command_in_{};
  ilogmr::scene_reset_t reset_in_{};
  EncodeBuffer<512> out_;

  // Scene and sequence bookkeeping.
  std::int64_t next_seq_ = 0;  // seq of the next state to publish
  std::int64_t episode_id_ = 0;
  std::int64_t episode_first_seq_ = 0;  // first seq published in the current episode
  std::int64_t sim_ticks_ = 0;          // sim clock in steps (resets advance it too)
  double dt_ = 0.01;

  // Latest accepted command.
  bool have_command_ = false;
  Vec2 command_velocity_{};
  std::int64_t command_seq_ = -1;
  Clock::time_point command_received_{};

  // Pending reset.
  bool reset_pending_ = false;
  Vec2 reset_object_{};
  Vec2 reset_start_{};

  SimNodeCounters counters_;
  Clock::time_point last_progress_{};
};

}  // namespace ilogmr::sim
