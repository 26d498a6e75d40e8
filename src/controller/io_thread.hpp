// The controller's I/O thread: every LCM callback (decode, admission, counting) and every
// publication (commands, status). It is the only place that touches LCM. Callbacks never let
// an exception escape, and every refused message is counted by reason.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "controller/config.hpp"
#include "controller/exchange.hpp"
#include "controller/learner.hpp"
#include "controller/state_gate.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "protocol/lcm_codec.hpp"

namespace ilogmr::controller {

//! What the I/O side saw and did (monotonic counters).
struct IoCounts {
  RejectionCounts rejected{};           //!< refused messages of every channel, per reason
  std::int64_t states = 0;              //!< [-] states admitted
  std::int64_t samples = 0;             //!< [-] samples passed to the learner
  std::int64_t modes = 0;               //!< [-] mode requests applied
  std::int64_t events = 0;              //!< [-] demonstration events applied
  std::int64_t commands_published = 0;  //!< [-] commands published
  std::int64_t status_published = 0;    //!< [-] status messages published
  std::int64_t publish_failures = 0;    //!< [-] encode or publish errors
  std::int64_t callback_errors = 0;     //!< [-] exceptions caught in callbacks
  std::int64_t lcm_errors = 0;          //!< [-] handle() errors (other than a file's end)
  std::int64_t backpressure_waits = 0;  //!< [-] lockstep states that waited for queue space
  std::int64_t states_dropped = 0;      //!< [-] lockstep states dropped while stopping
  std::int64_t resyncs = 0;             //!< [-] restarted state sources followed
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

 private:
  void run();
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_mode(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_event(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_sample(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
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
  lcm::Subscription* subs_[4] = {};
  std::string command_channel_;
  std::string status_channel_;

  // Callback-thread state.
  StateGate gate_;
  arm_state_t state_in_{};
  controller_mode_t mode_in_{};
  demo_event_t event_in_{};
  demo_sample_t sample_in_{};
  bool teaching_ = false;  // TEACH entered by a BEGIN event
  std::int32_t mode_before_teach_ = 0;

  // Publisher-thread state.
  EncodeBuffer<256> command_buf_;
  EncodeBuffer<512> status_buf_;
  std::uint64_t status_version_ = 0;

  std::array<std::atomic<std::int64_t>, static_cast<int>(Rejection::kCount_)> rejected_{};
  std::atomic<std::int64_t> states_{0}, samples_{0}, modes_{0}, events_{0}, commands_published_{0},
      status_published_{0}, publish_failures_{0}, callback_errors_{0}, lcm_errors_{0}, backpressure_waits_{0},
      states_dropped_{0}, resyncs_{0};
};

}  // namespace ilogmr::controller
