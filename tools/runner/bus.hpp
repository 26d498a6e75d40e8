// The experiment's own LCM node: it watches the state, command, status and demonstration-event
// channels and publishes scene resets and controller modes. It never commands the arm.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "ilogmr/controller_status_t.hpp"

namespace ilogmr::runner {

//! One arm_state_t as seen on the bus.
struct StateRecord {
  std::int64_t seq = 0;            //!< [-]
  std::int64_t episode = 0;        //!< [-]
  std::int64_t utime = 0;          //!< [us] simulation clock
  std::array<double, 2> hand{};    //!< [m]
  std::array<double, 2> start{};   //!< [m]
  std::array<double, 2> object{};  //!< [m]
};

//! One controller_status_t with where it fell in the state stream.
struct StatusRecord {
  ilogmr::controller_status_t msg;   //!< as received
  std::int64_t last_state_seq = -1;  //!< [-] seq of the newest state received before it
};

//! One velocity_command_t with its latency seen on the bus.
struct CommandRecord {
  std::int64_t state_seq = -1;       //!< [-]
  std::array<double, 2> velocity{};  //!< [m/s]
  std::int32_t flags = 0;            //!< [-]
  double latency_us = -1.0;          //!< [us] bus receipt of the state -> bus receipt of this command (-1: unknown)
};

//! Thread-safety: all members may be called from any thread; handlers run on the bus's own
//! thread and never throw into LCM.
class Bus {
 public:
  //! Opens the LCM URL and starts the receive thread. Throws std::runtime_error if LCM fails.
  explicit Bus(const std::string& url);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const std::string& url() const { return url_; }
  //! Publishes controller_mode_t.
  void publish_mode(int mode);
  //! Publishes scene_reset_t [m, robot frame].
  void publish_reset(const std::array<double, 2>& object, const std::array<double, 2>& start);

  //! Everything received since the last drain (then forgotten).
  struct Batch {
    std::vector<StateRecord> states;
    std::vector<StatusRecord> statuses;
    std::vector<CommandRecord> commands;
    std::vector<std::pair<int, std::int64_t>> demo_events;  //!< (type, demo_id)
  };
  Batch drain();
  //! Waits until new data arrives or the timeout passes; returns drain().
  Batch wait_drain(std::chrono::milliseconds timeout);

  std::optional<StateRecord> latest_state() const;
  std::optional<ilogmr::controller_status_t> latest_status() const;
  std::int64_t states_received() const;  //!< [-] since start
  std::int64_t rejected() const;         //!< [-] messages that failed to decode

 private:
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_event(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void loop();

  std::string url_;
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::condition_variable cv_;
  Batch pending_;
  std::optional<StateRecord> latest_state_;
  std::optional<ilogmr::controller_status_t> latest_status_;
  std::int64_t states_received_ = 0;
  std::int64_t rejected_ = 0;
  // Receipt time of recent states by seq (ring), for command latency.
  static constexpr std::size_t kRing = 4096;
  std::array<std::int64_t, kRing> ring_seq_{};
  std::array<std::chrono::steady_clock::time_point, kRing> ring_time_{};
  std::thread thread_;
};

}  // namespace ilogmr::runner
