// The demonstration recorder: turns the state stream between BEGIN and END into samples, commits
// each finished demonstration to the store, then publishes its samples on ILOGMR_SAMPLE so a
// running controller learns it at once.
//
// Samples: state k of a demonstration (the states after BEGIN up to the one before END) gives
// x_k = arm::make_state(hand_k, start_k, object_k) and y_k = (hand_{k+1} - hand_k) /
// (utime_{k+1} - utime_k), the forward finite difference over the simulation clock. This is the
// velocity that took the hand from state k to state k+1, i.e. the command that answered state k
// (the state's own hand_velocity lags one step behind), and it matches the paper's velocities
// computed from successive mouse positions. The last state of a demonstration has no successor
// and gives no sample.
//
// Threads: the LCM handlers only validate and buffer (bounded); commits and sample publishing run
// on the recorder's writer thread, so LCM handling is never blocked by the database.
//
// After a commit the recorder publishes a COMMITTED demo_event_t (demo id, sample count, its
// instance id: random 64-bit per run) and then the samples, each with that instance id: a
// controller learns only demonstrations announced so. A BEGIN whose END does not come within
// demo_timeout_s is dropped (the demonstrator died), as a CANCEL would.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "protocol/scene.hpp"
#include "store/demo_store.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::recorder {

//! Configuration of a Recorder.
struct RecorderOptions {
  std::size_t max_samples = 100'000;  //!< [-] longer demonstrations are refused (1000 s at 100 Hz)
  std::string source = "lcm";         //!< stored as each demonstration's source
  bool publish = true;                //!< publish committed samples on ILOGMR_SAMPLE
  store::Plausibility bounds;         //!< positions and steps of an arm's states (the CSV import uses the same)
  double publish_rate_hz =
      10'000.0;  //!< [1/s] pacing of sample messages (0: no pacing), so receivers' socket buffers keep up
  std::function<void(const std::string&)> log;  //!< one line per commit, refusal or failure (any thread)
  double demo_timeout_s = 300.0;  //!< [s] a demonstration whose END has not come after this is dropped (0: never)
  std::int64_t instance_id = 0;   //!< [-] announced with every commit (0: a random one is drawn)
};

//! Counters of a Recorder (a snapshot).
struct RecorderStats {
  std::int64_t states = 0;                 //!< [-] valid states received
  std::int64_t committed = 0;              //!< [-] demonstrations committed
  std::int64_t samples_published = 0;      //!< [-] demo_sample_t messages published
  std::int64_t cancelled = 0;              //!< [-] demonstrations dropped by CANCEL (or a new BEGIN)
  std::int64_t refused_too_long = 0;       //!< [-] demonstrations over max_samples
  std::int64_t refused_too_short = 0;      //!< [-] demonstrations with fewer than 2 states
  std::int64_t refused_scene_change = 0;   //!< [-] demonstrations during which the episode changed
  std::int64_t store_failures = 0;         //!< [-] commits the store refused (e.g. disk full)
  std::int64_t end_without_begin = 0;      //!< [-] END or CANCEL with no demonstration in progress
  std::int64_t timed_out = 0;              //!< [-] demonstrations dropped: no END within demo_timeout_s
  std::int64_t rejected_decode = 0;        //!< [-] messages that failed to decode
  std::int64_t rejected_nonfinite = 0;     //!< [-] states with NaN or Inf
  std::int64_t rejected_size = 0;          //!< [-] states with bad num_joints, events of unknown type
  std::int64_t rejected_out_of_order = 0;  //!< [-] states whose seq or utime does not increase
  //! [-] finite states that cannot come from an arm: a position beyond bounds.max_coordinate_m, a
  //! negative utime, a step from the previous state over bounds.max_step_s or faster than
  //! bounds.max_speed_m_s (each would give a
  //! velocity the store refuses, or overflow the time difference).
  std::int64_t rejected_implausible = 0;
};

//! Result of one commit, passed to the commit observer.
struct CommitReport {
  std::int64_t demo_id = -1;    //!< [-] id assigned by the store
  std::size_t num_samples = 0;  //!< [-]
  double duration_s = 0.0;      //!< [s] first to last state
};

//! Announces a committed demonstration (a COMMITTED demo_event_t with demo_id, the sample count and
//! source_id, twice, on ILOGMR_DEMO_EVENT), then publishes its samples on ILOGMR_SAMPLE (index
//! 0..n-1, count n, source_id), paced at rate_hz messages per second (0: as fast as possible).
//! Returns how many samples were published.
std::int64_t publish_samples(lcm::LCM& lcm, std::int64_t demo_id, const std::vector<store::Sample>& samples,
                             double rate_hz, std::int64_t source_id);
//! publish_samples for a task space's demonstration: COMMITTED (twice), then one task_sample_t
//! per sample on channels::kTaskSample (points and the dim-sized velocity). Returns the count published.
std::int64_t publish_point_samples(lcm::LCM& lcm, std::int64_t demo_id, const task::TaskSpace& space,
                                   const std::vector<store::PointSample>& samples, double rate_hz,
                                   std::int64_t source_id);
//! A random 64-bit instance id, never 0.
std::int64_t draw_instance_id();

class Recorder {
 public:
  //! Subscribes to ILOGMR_DEMO_EVENT and ILOGMR_STATE on `lcm` and starts the writer thread.
  //! `lcm` and `store` must outlive the recorder. Throws std::invalid_argument on bad options.
  Recorder(lcm::LCM& lcm, store::DemoStore& store, RecorderOptions options = {});
  //! Commits what is queued, then stops the writer thread and unsubscribes.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  //! Handles one encoded demo_event_t (called by the LCM handler; never throws).
  void on_event(const void* data, std::int64_t size) noexcept;
  //! Handles one encoded arm_state_t (called by the LCM handler; never throws).
  void on_state(const void* data, std::int64_t size) noexcept;
  //! Blocks until every finished demonstration is committed and published.
  void flush();
  //! Called on the writer thread after each successful commit and publish.
  void set_on_commit(std::function<void(const CommitReport&)> f);
  //! A snapshot of the counters (any thread).
  RecorderStats stats() const;
  //! True while a demonstration is being collected.
  bool collecting() const;
  //! Drops the demonstration in progress if its END is overdue (demo_timeout_s). Call from the
  //! thread that handles LCM (on_state checks too); never throws.
  void poll() noexcept;
  //! [-] the id announced with every commit.
  std::int64_t instance_id() const { return options_.instance_id; }

 private:
  struct Raw {
    std::int64_t utime;
    scene::Vec2 hand, start, object;
  };
  struct Job {
    std::vector<Raw> states;
  };
  void writer_loop();
  void finish_demo();
  void drop_demo(std::int64_t RecorderStats::*counter, const std::string& why);
  void log(const std::string& line) const;

  lcm::LCM& lcm_;
  store::DemoStore& store_;
  RecorderOptions options_;
  std::vector<lcm::Subscription*> subs_;

  // LCM-handler side (one thread at a time).
  std::atomic<bool> collecting_{false};
  bool overflowed_ = false;
  std::int64_t episode_ = 0;
  bool have_seq_ = false;
  std::int64_t last_seq_ = 0;
  std::chrono::steady_clock::time_point begin_time_{};
  std::vector<Raw> current_;

  // Shared with the writer thread.
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::condition_variable idle_cv_;
  std::deque<Job> queue_;
  bool busy_ = false;
  bool stop_ = false;
  RecorderStats stats_;
  std::function<void(const CommitReport&)> on_commit_;
  std::thread writer_;
};

}  // namespace ilogmr::recorder
