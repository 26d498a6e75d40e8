// The controller's I/O thread: every LCM callback (decode, admission, counting) and every
// publication (commands, status). It is the only place that touches LCM. Callbacks never let
// an exception escape, and every refused message is counted by reason.
//
// What it learns: only the samples of a demonstration that a recorder announced with a COMMITTED
// event (demo id, sample count, the recorder's instance id) before its samples; each sample must
// carry that id, count and instance id, have positions within store::Plausibility, a speed within
// max_sample_speed_factor x the speed limit, and fit within the learning-rate bound (a token bucket
// of max_learn_rate samples/s holding 2 s). LCM has no authentication: this keeps mistakes and
// casual strangers out (samples nobody announced, a second recorder's, a flood, a hand faster than
// a hand), not someone who copies the recorder's messages.
//
// A BEGIN whose END does not come within teach_timeout_s ends TEACH as a CANCEL would. Another
// controller's status (another instance id) in REPRODUCE while this one reproduces makes this one
// go IDLE (the tick sends one zero command, then nothing) and say why on stderr and in its status.
//
// Under a flood (thousands of garbage messages a second on the input channels, a busy machine):
// each message is refused on its size and 8-byte fingerprint before any decoding (counted as
// decode rejections, and apart as length/fingerprint), a burst of handling is bounded in time and
// the commands the ticks queue are published between its messages, and with --sched-fifo P this
// thread runs SCHED_FIFO P-1 (below the control thread, which it never preempts) as does LCM's
// udpm receive thread, so that a busy machine does not make them drop or delay the good states.
// At exit the thread reports on stderr what it refused and what the kernel dropped on its socket.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "controller/config.hpp"
#include "controller/exchange.hpp"
#include "controller/learner.hpp"
#include "controller/state_gate.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "ilogmr/task_sample_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/lcm_codec.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::controller {

//! What the I/O side saw and did (monotonic counters).
struct IoCounts {
  RejectionCounts rejected{};               //!< refused messages of every channel, per reason
  std::int64_t states = 0;                  //!< [-] states admitted
  std::int64_t samples = 0;                 //!< [-] samples passed to the learner
  std::int64_t modes = 0;                   //!< [-] mode requests applied
  std::int64_t events = 0;                  //!< [-] demonstration events applied
  std::int64_t commands_published = 0;      //!< [-] commands published
  std::int64_t status_published = 0;        //!< [-] status messages published
  std::int64_t publish_failures = 0;        //!< [-] encode or publish errors
  std::int64_t callback_errors = 0;         //!< [-] exceptions caught in callbacks
  std::int64_t lcm_errors = 0;              //!< [-] handle() errors (other than a file's end)
  std::int64_t backpressure_waits = 0;      //!< [-] lockstep states that waited for queue space
  std::int64_t states_dropped = 0;          //!< [-] lockstep states dropped while stopping
  std::int64_t resyncs = 0;                 //!< [-] restarted state sources followed
  std::int64_t rejected_implausible = 0;    //!< [-] samples with a position beyond store::Plausibility
  std::int64_t rejected_too_fast = 0;       //!< [-] samples faster than max_sample_speed_factor x max speed
  std::int64_t rejected_uncommitted = 0;    //!< [-] samples of no COMMITTED demonstration (or another count/source)
  std::int64_t rejected_rate = 0;           //!< [-] samples beyond the learning-rate bound
  std::int64_t rejected_events = 0;         //!< [-] COMMITTED events refused (bad count, id announced differently)
  std::int64_t commits_announced = 0;       //!< [-] COMMITTED events accepted
  std::int64_t teach_timeouts = 0;          //!< [-] teach phases ended for want of an END
  std::int64_t other_controller_stops = 0;  //!< [-] times another commanding controller made this one stop
  std::int64_t other_statuses = 0;          //!< [-] statuses heard from other controllers
  std::int64_t received = 0;                //!< [-] messages handed to the callbacks (every channel)
  std::int64_t rejected_length = 0;         //!< [-] of rejected[kDecode]: not the type's size, not decoded
  std::int64_t rejected_fingerprint = 0;    //!< [-] of rejected[kDecode]: another type's fingerprint, not decoded
  //! Samples refused on the I/O side for the reasons above (the status adds them to rejected_samples).
  std::int64_t refused_samples() const {
    return rejected_implausible + rejected_too_fast + rejected_uncommitted + rejected_rate;
  }
};

class IoThread {
 public:
  //! References must outlive the IoThread.
  IoThread(const ControllerConfig& config, Exchange& exchange, Learner& learner);
  ~IoThread();  //!< joins (call stop() on the controller first)
  IoThread(const IoThread&) = delete;
  IoThread& operator=(const IoThread&) = delete;

  //! Subscribes on `input` and starts the thread, which publishes on `output`. With
  //! handle_input the thread also calls input.handle(); otherwise another thread does (e.g. an
  //! in-process simulator sharing a memq:// instance), and the callbacks run there — always
  //! from that one thread.
  void start(lcm::LCM& input, lcm::LCM& output, bool handle_input);
  //! Removes the subscriptions (waits for a callback in progress). Call before join() when
  //! another thread dispatches the callbacks.
  void unsubscribe();
  //! Waits until the thread has published everything the control thread queued before it set
  //! Exchange::control_done, then joins. Idempotent.
  void join();
  //! Counters so far (any thread).
  IoCounts counts() const;
  //! Random 64-bit id of this controller, drawn at construction, never 0 (the status's instance_id).
  std::int64_t instance_id() const { return instance_id_; }

 private:
  void run();
  void drain_input();
  void report_input() const;
  template <class Msg>
  bool decode_input(const lcm::ReceiveBuffer* rbuf, Msg& out);
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_mode(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_event(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_sample(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_task_sample(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void handle_task_sample();
  bool admit_task_state(const lcm::ReceiveBuffer* rbuf, std::int64_t now_us, StateSlot& slot);
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void handle_sample();
  void announce(const demo_event_t& e);
  bool take_learning_token(std::int64_t now_us);
  void check_teach_timeout(std::int64_t now_us);
  void end_teach();
  void handle_state(const lcm::ReceiveBuffer* rbuf);
  void reject(Rejection r);
  void publish_commands();
  void publish_status();
  void set_mode(std::int32_t mode);

  const ControllerConfig& config_;
  Exchange& ex_;
  Learner& learner_;
  lcm::LCM* input_ = nullptr;
  lcm::LCM* output_ = nullptr;
  bool handle_input_ = false;
  bool input_is_file_ = false;
  std::thread thread_;
  lcm::Subscription* subs_[5] = {};
  std::string command_channel_;
  std::string status_channel_;

  // Callback-thread state.
  StateGate gate_;
  arm_state_t state_in_{};
  controller_mode_t mode_in_{};
  demo_event_t event_in_{};
  demo_sample_t sample_in_{};
  task_state_t task_state_in_{};
  task_sample_t task_sample_in_{};
  bool teaching_ = false;  // TEACH entered by a BEGIN event
  std::int32_t mode_before_teach_ = 0;
  std::int64_t teach_since_us_ = 0;  // [us] monotonic time of the BEGIN
  struct Announced {
    std::int32_t count = 0;         // [-] samples of the committed demonstration
    std::int64_t source_id = 0;     // [-] the recorder's instance id
    std::int64_t announced_us = 0;  // [us] monotonic time of the (latest) COMMITTED
  };
  std::map<std::int64_t, Announced> announced_;  // demo id -> its COMMITTED (bounded)
  double learn_tokens_ = 0.0;                    // [samples] token bucket of the learning-rate bound
  std::int64_t learn_refill_us_ = 0;             // [us] monotonic time of the last refill
  controller_status_t status_in_{};
  store::Plausibility bounds_;
  std::int64_t instance_id_ = 0;

  // Publisher-thread state.
  EncodeBuffer<256> command_buf_;
  EncodeBuffer<256> task_command_buf_;
  EncodeBuffer<512> status_buf_;
  std::uint64_t status_version_ = 0;

  std::array<std::atomic<std::int64_t>, static_cast<int>(Rejection::kCount_)> rejected_{};
  std::atomic<std::int64_t> states_{0}, samples_{0}, modes_{0}, events_{0}, commands_published_{0},
      status_published_{0}, publish_failures_{0}, callback_errors_{0}, lcm_errors_{0}, backpressure_waits_{0},
      states_dropped_{0}, resyncs_{0};
  std::atomic<std::int64_t> rejected_implausible_{0}, rejected_too_fast_{0}, rejected_uncommitted_{0},
      rejected_rate_{0}, rejected_events_{0}, commits_announced_{0}, teach_timeouts_{0}, other_controller_stops_{0},
      other_statuses_{0};
  std::atomic<std::int64_t> received_{0}, rejected_length_{0}, rejected_fingerprint_{0};
  std::string fifo_note_;                           // how the scheduling went (reported at exit)
  std::atomic<std::int32_t> stop_reason_{0};        // controller_status_t::STOP_*
  std::atomic<std::int64_t> other_instance_id_{0};  // the other controller heard commanding
};

}  // namespace ilogmr::controller
