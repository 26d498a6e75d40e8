// Helpers shared by the controller tests: synthetic demonstrations and states, message encoding,
// and a thread-safe collector of the controller's output on an LCM instance.
#pragma once

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "controller/learner.hpp"
#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"
#include "protocol/scene.hpp"

namespace ctltest {

using ilogmr::arm_state_t;
using ilogmr::controller_status_t;
using ilogmr::velocity_command_t;
using ilogmr::controller::Demo;

//! A demonstration that moves the hand from start towards object at a bounded speed [m/s];
//! sampled every dt [s]. y is the hand velocity, x the paper's 8-D state.
inline Demo reach_demo(std::int64_t id, std::array<double, 2> start, std::array<double, 2> object, int n,
                       double dt = 0.01, double speed = 0.3) {
  Demo d;
  d.id = id;
  double hand[2] = {start[0], start[1]};
  for (int i = 0; i < n; ++i) {
    double v[2] = {object[0] - hand[0], object[1] - hand[1]};
    const double gain = 2.0;
    v[0] *= gain;
    v[1] *= gain;
    const double s = std::hypot(v[0], v[1]);
    if (s > speed) {
      v[0] *= speed / s;
      v[1] *= speed / s;
    }
    ilogmr::store::Sample smp;
    smp.utime = static_cast<std::int64_t>(i) * 10000;
    const auto x = ilogmr::arm::make_state(hand, start.data(), object.data());
    for (int k = 0; k < 8; ++k) smp.state[static_cast<std::size_t>(k)] = x[static_cast<std::size_t>(k)];
    smp.velocity = {v[0], v[1]};
    d.samples.push_back(smp);
    hand[0] += v[0] * dt;
    hand[1] += v[1] * dt;
  }
  return d;
}

//! `count` reach demonstrations of n samples each, starts in the central square and objects in
//! random corners of the experiment's scene (seeded).
inline std::vector<Demo> reach_demos(int count, int n, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Demo> demos;
  for (int i = 0; i < count; ++i) {
    const auto corner = static_cast<ilogmr::scene::Region>(1 + (i % 4));
    const auto c = ilogmr::scene::region_center(corner);
    const std::array<double, 2> object{c[0] + u(rng) * ilogmr::scene::kRegionHalf,
                                       c[1] + u(rng) * ilogmr::scene::kRegionHalf};
    const std::array<double, 2> start{ilogmr::scene::kCenter[0] + u(rng) * ilogmr::scene::kStartHalf,
                                      ilogmr::scene::kCenter[1] + u(rng) * ilogmr::scene::kStartHalf};
    demos.push_back(reach_demo(i + 1, start, object, n));
  }
  return demos;
}

//! A valid arm state.
inline arm_state_t make_state(
    std::int64_t seq, std::array<double, 2> hand, std::array<double, 2> start = ilogmr::scene::kCenter,
    std::array<double, 2> object = ilogmr::scene::region_center(ilogmr::scene::Region::kUpperLeft)) {
  arm_state_t s{};
  s.utime = 1000000 + seq * 10000;
  s.seq = seq;
  s.episode_id = 0;
  s.hand[0] = hand[0];
  s.hand[1] = hand[1];
  s.start[0] = start[0];
  s.start[1] = start[1];
  s.object[0] = object[0];
  s.object[1] = object[1];
  s.num_joints = 3;
  return s;
}

//! Encoded bytes of a message.
template <class Msg>
std::vector<std::uint8_t> encode(const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

//! Appends a state to an LCM log as the state channel's event `eventnum`, stamped with its utime.
inline void write_state(lcm::LogFile& log, const arm_state_t& s, std::int64_t eventnum) {
  const auto bytes = encode(s);
  lcm::LogEvent e;
  e.eventnum = eventnum;
  e.timestamp = s.utime;
  e.channel = ilogmr::channels::kState;
  e.datalen = static_cast<std::int32_t>(bytes.size());
  e.data = const_cast<std::uint8_t*>(bytes.data());
  log.writeEvent(&e);
}

//! Publishes a message's bytes on a channel.
template <class Msg>
void publish(lcm::LCM& lcm, const char* channel, const Msg& m) {
  const auto b = encode(m);
  lcm.publish(channel, b.data(), static_cast<unsigned int>(b.size()));
}

//! Collects the controller's commands and statuses; callbacks may run on any one thread.
class Collector {
 public:
  explicit Collector(lcm::LCM& lcm) : lcm_(lcm) {
    subs_.push_back(lcm.subscribe(ilogmr::channels::kCommand, &Collector::on_command, this));
    subs_.push_back(lcm.subscribe(ilogmr::channels::kStatus, &Collector::on_status, this));
  }
  ~Collector() {
    for (auto* s : subs_) lcm_.unsubscribe(s);
  }
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;

  //! Waits until pred() (called under the lock) holds, or the timeout.
  bool wait(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, timeout, pred);
  }
  std::vector<velocity_command_t> commands() {
    std::lock_guard<std::mutex> lock(mu_);
    return commands_;
  }
  std::vector<controller_status_t> statuses() {
    std::lock_guard<std::mutex> lock(mu_);
    return statuses_;
  }
  std::size_t num_commands() {
    std::lock_guard<std::mutex> lock(mu_);
    return commands_.size();
  }
  controller_status_t last_status() {
    std::lock_guard<std::mutex> lock(mu_);
    return statuses_.empty() ? controller_status_t{} : statuses_.back();
  }
  //! Unlocked access for use inside wait() predicates.
  std::vector<velocity_command_t>& commands_locked() { return commands_; }
  std::vector<controller_status_t>& statuses_locked() { return statuses_; }
  std::size_t bad_messages() {
    std::lock_guard<std::mutex> lock(mu_);
    return bad_;
  }

 private:
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    velocity_command_t c{};
    std::lock_guard<std::mutex> lock(mu_);
    if (ilogmr::decode_exact(rbuf->data, rbuf->data_size, c)) {
      commands_.push_back(c);
    } else {
      ++bad_;
    }
    cv_.notify_all();
  }
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    controller_status_t s{};
    std::lock_guard<std::mutex> lock(mu_);
    if (ilogmr::decode_exact(rbuf->data, rbuf->data_size, s)) {
      statuses_.push_back(s);
    } else {
      ++bad_;
    }
    cv_.notify_all();
  }

  lcm::LCM& lcm_;
  std::vector<lcm::Subscription*> subs_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<velocity_command_t> commands_;
  std::vector<controller_status_t> statuses_;
  std::size_t bad_ = 0;
};

//! Runs lcm.handleTimeout() on its own thread until destroyed (the owner of a memq:// instance).
class Handler {
 public:
  explicit Handler(lcm::LCM& lcm)
      : thread_([this, &lcm] {
          while (!stop_) lcm.handleTimeout(5);
        }) {}
  ~Handler() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

//! A fresh temporary directory, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ilogmr-ctl-XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace ctltest
