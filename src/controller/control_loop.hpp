// The controller: a control thread (fixed-rate loop on absolute deadlines, or one tick per new
// state in lockstep), an I/O thread (all LCM handling and publishing) and a learner thread
// (sample insertion, model rebuilds). Used by the daemon's main() and, in-process, by tests.
//
// Threads and what they share (controller/exchange.hpp):
//   I/O      -> control : latest state (seqlock box) or, in lockstep, every state (SPSC ring)
//   control  -> I/O     : commands (SPSC ring), tick status (seqlock box), a wake-up (eventfd)
//   I/O      -> learner : samples and deletions (mutex-guarded queue; never the control thread)
//   learner  -> control : a fresh model after a deletion (atomic pointer; freed by the learner)
// The tick never allocates (counted by controller/alloc_counter.hpp), never locks, never logs.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "controller/config.hpp"
#include "controller/exchange.hpp"
#include "controller/io_thread.hpp"
#include "controller/learner.hpp"
#include "controller/limits.hpp"
#include "controller/state_gate.hpp"
#include "controller/tick_stats.hpp"
#include "ilogmr/model.hpp"

namespace ilogmr::controller {

//! Everything the controller counted, for the exit report and for tests.
struct RunSummary {
  std::int64_t ticks = 0;                //!< [-] control ticks run
  std::int64_t overruns = 0;             //!< [-] deadlines missed (fixed rate)
  std::int64_t predictions = 0;          //!< [-] ticks that ran the model
  std::int64_t prediction_failures = 0;  //!< [-] predictions that gave no usable command (zero sent)
  std::int64_t commands_queued = 0;      //!< [-] commands handed to the I/O thread
  std::int64_t commands_dropped = 0;     //!< [-] commands lost because the I/O queue was full
  std::int64_t clamped = 0;              //!< [-] commands clamped by the limits
  std::int64_t stale_ticks = 0;          //!< [-] ticks with no fresh state (zero sent in reproduce)
  std::int64_t tick_allocations = 0;     //!< [-] heap allocations inside ticks (must be 0)
  TickSummary compute;                   //!< [us] whole-run tick compute time (complete after stop())
  double control_cpu_s = 0.0;            //!< [s] CPU time of the control thread (complete after stop())
  IoCounts io;                           //!< I/O side
  LearnerCounts learner;                 //!< learner side
  std::int64_t store_size = 0;           //!< [-] samples in the newest model
  std::int64_t demos = 0;                //!< [-] demonstrations held
  bool shutdown_command = false;         //!< the final FLAG_SHUTDOWN zero command was queued
  //! Multi-line human-readable report.
  std::string to_string() const;
};

class Controller {
 public:
  //! Validates the configuration and builds the model from `demos` (may take a while). Throws
  //! std::invalid_argument (configuration) or std::runtime_error (refused stored data).
  Controller(const ControllerConfig& config, std::vector<Demo> demos);
  ~Controller();  //!< stop()
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  //! Opens config.url (and config.output_url) and starts the threads. Throws
  //! std::runtime_error if an LCM URL cannot be opened.
  void start();
  //! Starts on an existing LCM instance (e.g. one memq:// shared with an in-process sim),
  //! publishing on it too unless config.output_url is set. With handle_input the I/O thread calls
  //! handle(); pass false when another thread already does (SimNode::run), and the controller's
  //! callbacks run on that thread. `shared` must outlive stop().
  void start(lcm::LCM& shared, bool handle_input);
  //! Stops the control thread, publishes the final zero command (FLAG_SHUTDOWN; not in teach mode)
  //! and status, then stops the I/O and learner threads. Idempotent.
  void stop();

  //! True once a file:// input has ended and (lockstep) every state was ticked (replays).
  bool finished() const { return finished_.load(std::memory_order_acquire); }
  //! True between start() and stop().
  bool running() const { return running_; }
  //! Counters so far; compute is filled in by stop().
  RunSummary summary() const;
  //! Warnings of the real-time setup (mlockall, SCHED_FIFO) made by start(): what failed.
  const std::vector<std::string>& warnings() const { return warnings_; }
  //! What the real-time setup achieved ("memory locked", ...), made by start().
  const std::vector<std::string>& notes() const { return notes_; }
  //! The validated configuration.
  const ControllerConfig& config() const { return config_; }
  //! The learner (tests: wait_idle()).
  Learner& learner() { return *learner_; }

 private:
  void start_threads(lcm::LCM& input, lcm::LCM& output, bool handle_input);
  void control_main();
  void warm_up();
  void run_fixed_rate();
  void run_lockstep();
  void tick(const StateSlot* fresh, std::int64_t now_us, std::int32_t mode);
  void predict_command(Model& model, task_command_t& cmd);
  void maybe_snapshot_status(std::int64_t now_ns, bool force);
  void queue_stop_command();  // one zero FLAG_SHUTDOWN command (leaving REPRODUCE for IDLE)
  void finish_control();

  ControllerConfig config_;
  Limits limits_;
  std::unique_ptr<Exchange> ex_;
  std::unique_ptr<Learner> learner_;
  std::unique_ptr<IoThread> io_;
  std::unique_ptr<lcm::LCM> owned_input_;
  std::unique_ptr<lcm::LCM> owned_output_;
  std::thread control_thread_;
  bool running_ = false;
  bool stopped_ = false;
  std::atomic<bool> stop_control_{false};
  std::atomic<bool> finished_{false};
  std::vector<std::string> warnings_;
  std::vector<std::string> notes_;

  // Control-thread state (sized at construction).
  Prediction prediction_{};
  Watchdog watchdog_;
  TickWindow window_;
  TickHistogram histogram_;
  arm_state_t state_{};
  std::array<double, 24> positions_{};    // [m] the newest task_state_t's points (generic path)
  std::array<double, kMaxStateDim> x_{};  // the generic path's x
  bool have_state_ = false;
  bool was_stale_ = true;
  bool reset_warm_start_ = true;
  bool in_episode_ = false;          // a prediction has run since the model's memory was last reset
  double episode_max_us_ = 0.0;      // [us] longest tick since then (controller_status_t)
  double episode_cpu_max_us_ = 0.0;  // [us] longest prediction since then, thread CPU time
  std::int32_t last_mode_ = -1;
  std::int64_t next_status_ns_ = 0;
  std::int64_t status_period_ns_ = 0;
  int last_num_framings_ = 0;
  std::int32_t last_prediction_status_ = 0;  // controller_status_t::PREDICTION_* of the newest prediction
  std::int32_t last_failure_ = 0;            // ... of the newest failed one
  double last_weight_[kMaxFramings] = {};
  double last_error_[kMaxFramings] = {};
  TickSummary final_compute_{};
  double control_cpu_s_ = 0.0;
  std::atomic<bool> shutdown_command_{false};

  std::atomic<std::int64_t> ticks_{0}, overruns_{0}, predictions_{0}, prediction_failures_{0}, commands_queued_{0},
      commands_dropped_{0}, clamped_{0}, stale_ticks_{0};
};

}  // namespace ilogmr::controller
