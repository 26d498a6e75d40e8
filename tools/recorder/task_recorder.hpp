// The recorder of a declared task space: the task_state_t stream between BEGIN and END on
// ILOGMR_DEMO_EVENT becomes a demonstration of points (each state's points, the controlled point's
// forward-difference velocity), committed to a schema-2 store of that space and published as
// task_sample_t (after its COMMITTED event) so that a running controller learns it at once.
// Commits on the LCM-handling thread (the arm's Recorder has a writer thread; a task-space
// demonstration is committed in one transaction the same way).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "protocol/task_space.hpp"
#include "store/demo_store.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::recorder {

struct TaskRecorderOptions {
  std::size_t max_samples = 100'000;            //!< [-] longer demonstrations are refused
  std::string source = "lcm";                   //!< stored as each demonstration's source
  bool publish = true;                          //!< publish committed samples on ILOGMR_TASK_SAMPLE
  double publish_rate_hz = 10'000.0;            //!< [1/s] pacing of sample messages (0: none)
  std::int64_t instance_id = 0;                 //!< [-] announced with every commit (0: a random one)
  std::function<void(const std::string&)> log;  //!< one line per commit or refusal
};

//! Counters (monotonic).
struct TaskRecorderStats {
  std::int64_t states = 0;     //!< [-] states admitted (while collecting or not)
  std::int64_t committed = 0;  //!< [-] demonstrations committed
  std::int64_t samples_published = 0;
  std::int64_t refused = 0;         //!< [-] demonstrations refused (too short or long, scene changed, store error)
  std::int64_t cancelled = 0;       //!< [-] CANCEL or a new BEGIN
  std::int64_t rejected_state = 0;  //!< [-] states refused: decode, dim, points, validity, NaN, bounds, order
};

class TaskRecorder {
 public:
  //! Subscribes on `lcm`; `lcm` and `store` (a store of `space`) must outlive it.
  TaskRecorder(lcm::LCM& lcm, store::DemoStore& store, task::TaskSpace space, TaskRecorderOptions options = {});
  ~TaskRecorder();
  TaskRecorder(const TaskRecorder&) = delete;
  TaskRecorder& operator=(const TaskRecorder&) = delete;
  const TaskRecorderStats& stats() const { return stats_; }
  bool collecting() const { return collecting_; }

 private:
  void on_event(const lcm::ReceiveBuffer* rbuf, const std::string&);
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&);
  void finish();
  void refuse(const std::string& why);

  lcm::LCM& lcm_;
  store::DemoStore& store_;
  task::TaskSpace space_;
  TaskRecorderOptions options_;
  store::Plausibility bounds_;
  std::vector<lcm::Subscription*> subs_;
  bool collecting_ = false;
  std::int64_t episode_ = 0;
  std::int64_t last_seq_ = -1;
  std::vector<std::int64_t> utimes_;
  std::vector<std::vector<double>> positions_;
  TaskRecorderStats stats_;
};

}  // namespace ilogmr::recorder
