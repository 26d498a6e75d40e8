// What the controller's threads share: the boxes and rings between the I/O thread (LCM
// callbacks, publishing) and the control thread, and the two wake-up primitives.
#pragma once

#include <semaphore.h>

#include <array>
#include <atomic>
#include <cstdint>

#include "controller/boxes.hpp"
#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "ilogmr/task_command_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/clock.hpp"  // wall_utime(): a message's utime

namespace ilogmr::controller {

//! An admitted state with its arrival time and the mode in force when it arrived.
struct StateSlot {
  //! The decoded, admitted arm state; on the generic path (a task_state_t) only its utime, seq
  //! and episode_id are set, and the points are in `positions`.
  arm_state_t state{};
  std::array<double, 24> positions{};  //!< [m] generic path: task_state_t::position (point i at [i * dim])
  std::int64_t arrival_us = 0;         //!< [us] monotonic clock at admission
  std::int32_t mode = 0;               //!< controller_mode_t constant at admission
  std::int32_t pad = 0;
};

//! Wakes a thread waiting in poll(): an eventfd. notify() is one non-blocking write(2);
//! it never blocks and never allocates.
class Wakeup {
 public:
  Wakeup();  //!< throws std::runtime_error if the eventfd cannot be created
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;
  void notify();                  //!< any thread
  void drain();                   //!< the waiting thread, after poll() reported it readable
  int fd() const { return fd_; }  //!< for poll()

 private:
  int fd_ = -1;
};

//! Counting semaphore the control thread waits on in lockstep (sem_clockwait on the monotonic
//! clock); post() never blocks.
class Semaphore {
 public:
  Semaphore();
  ~Semaphore();
  Semaphore(const Semaphore&) = delete;
  Semaphore& operator=(const Semaphore&) = delete;
  void post();  //!< any thread
  //! Waits until posted or the monotonic clock reaches deadline_ns [ns]; true if posted.
  bool wait_until(std::int64_t deadline_ns);
  //! Consumes every pending post without waiting.
  void clear();

 private:
  sem_t sem_{};
};

//! [ns] CLOCK_MONOTONIC now.
std::int64_t monotonic_ns();
//! Sleeps until the monotonic clock reaches deadline_ns [ns] (clock_nanosleep, TIMER_ABSTIME).
void sleep_until_ns(std::int64_t deadline_ns);

//! The exchange between the I/O thread and the control thread.
struct Exchange {
  static constexpr std::size_t kStateQueue = 1024;   //!< lockstep states in flight
  static constexpr std::size_t kCommandQueue = 256;  //!< commands awaiting publication

  SeqlockBox<StateSlot> latest_state;            //!< I/O -> control (fixed rate)
  SpscRing<StateSlot, kStateQueue> state_queue;  //!< I/O -> control (lockstep)
  //! control -> I/O. The arm's commands too: the I/O thread publishes a velocity_command_t of its
  //! first two velocity and four covariance entries (the same values, so the same bytes).
  SpscRing<task_command_t, kCommandQueue> commands;
  SeqlockBox<controller_status_t> status;  //!< control -> I/O, tick fields
  std::atomic<std::int32_t> mode{0};       //!< current mode (I/O writes)
  std::atomic<bool> input_ended{false};    //!< file:// input reached its end
  std::atomic<bool> control_done{false};   //!< control thread queued its last output
  Wakeup io_wakeup;                        //!< control -> I/O: something to publish
  Semaphore control_wakeup;                //!< I/O -> control: a state arrived (lockstep)
};

}  // namespace ilogmr::controller
