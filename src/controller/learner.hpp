// The controller's learner: owns the Models, keeps the demonstrations (demo_id -> samples),
// inserts arriving samples on its own thread (never the control thread), and on a deletion
// builds a fresh Model without the demonstration and hands it to the control thread through an
// atomic pointer swap. The control thread never frees a Model: the one it gives up is retired
// to the learner, which frees it.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "ilogmr/demo_sample_t.hpp"
#include "ilogmr/model.hpp"
#include "store/demo_store.hpp"
#include "store/plausibility.hpp"

namespace ilogmr::controller {

//! One stored demonstration, as loaded at start-up.
struct Demo {
  std::int64_t id = 0;                 //!< [-] demonstration id (the store's)
  std::vector<store::Sample> samples;  //!< in index order (the arm's)
  //! A task space's samples when `samples` is empty: x (state_dim values each) and y (output_dim
  //! values each), flat, in index order; built from the stored points by TaskSpace::make_state.
  std::vector<double> xs, ys;
};

//! What the learner did with the samples and deletions it was given (monotonic counters).
struct LearnerCounts {
  std::int64_t inserted = 0;           //!< [-] samples inserted into the model (start-up included)
  std::int64_t duplicates = 0;         //!< [-] samples whose (demo_id, index) was already held: ignored
  std::int64_t count_mismatch = 0;     //!< [-] samples whose count differs from their demonstration's
  std::int64_t late = 0;               //!< [-] samples of an already deleted demonstration
  std::int64_t model_refused = 0;      //!< [-] samples the model refused (store full, invalid)
  std::int64_t queue_full = 0;         //!< [-] samples refused because too many were pending
  std::int64_t deletions = 0;          //!< [-] demonstrations forgotten
  std::int64_t unknown_deletions = 0;  //!< [-] deletions of a demonstration not held
  std::int64_t rebuilds = 0;           //!< [-] fresh models built after deletions
  std::int64_t swaps = 0;              //!< [-] fresh models taken over by the control thread
  std::int64_t errors = 0;             //!< [-] batches abandoned on an exception (e.g. out of memory)
  //! [-] samples (stored or arriving) with a position beyond store::Plausibility or a speed beyond the
  //! sample speed bound: left out, since one of them dominates the running standardization of
  //! every dimension it touches (one stored 1e3 m/s sample moved commands by up to 143 m/s)
  std::int64_t implausible = 0;
  //! Samples refused for any reason (the status's rejected_samples).
  std::int64_t refused() const { return duplicates + count_mismatch + late + model_refused + queue_full + implausible; }
};

class Learner {
 public:
  //! Builds the first model from `demos` (on the calling thread, before start()). Throws
  //! std::invalid_argument for invalid options and std::runtime_error naming the demonstration
  //! and sample when stored data is refused (non-finite, more than the capacity). A stored sample
  //! with a finite position beyond store::Plausibility, or faster than max_sample_speed [m/s] (the
  //! bound the I/O thread applies to arriving samples), is left out and counted (implausible), with a
  //! line in warnings().
  Learner(const Options& options, std::vector<Demo> demos, std::size_t max_pending,
          double max_sample_speed = std::numeric_limits<double>::infinity());
  ~Learner();  //!< stops the thread and frees every model
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  //! Starts the learner thread.
  void start();
  //! Stops and joins the learner thread (pending items are dropped). Idempotent.
  void stop();

  //! Queues a value-checked sample for insertion; false (counted) when max_pending are queued.
  //! Any thread except the control thread (takes a mutex).
  bool submit_sample(const demo_sample_t& sample);
  //! The same for a sample given as x (options.state_dim values) and y (output_dim values): the
  //! generic path, whose x the I/O thread builds from a task_sample_t's points.
  bool submit_xy(std::int64_t demo_id, std::int32_t index, std::int32_t count, const double* x, const double* y);
  //! Queues the deletion of a demonstration; false (counted as queue_full) when 2 x max_pending
  //! items are queued. Any thread except the control thread.
  bool submit_delete(std::int64_t demo_id);
  //! Blocks until every item submitted so far is processed (or the timeout expires); true if
  //! idle. A fresh model is then pending or taken over. Tests and tools only.
  bool wait_idle(std::chrono::milliseconds timeout) const;

  //! The model to predict with. Takes over a fresh model if one is pending (its predecessor is
  //! retired to the learner); never frees, never allocates, never blocks. Control thread only.
  Model* control_model();
  //! True if the last control_model() call switched models. Control thread only.
  bool swapped() const { return swapped_; }

  //! [-] samples in the newest model (any thread).
  std::int64_t store_size() const { return store_size_.load(std::memory_order_relaxed); }
  //! [-] demonstrations held (any thread).
  std::int64_t demos() const { return demos_.load(std::memory_order_relaxed); }
  //! Counters so far (any thread).
  LearnerCounts counts() const;
  //! What the constructor left out of the stored data, one line each (at most a few).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  using X = std::array<double, kMaxStateDim>;   // x in its first options_.state_dim entries
  using Y = std::array<double, kMaxOutputDim>;  // y in its first options_.output_dim entries
  struct Item {
    bool is_delete = false;
    std::int64_t demo_id = 0;
    std::int32_t index = 0;
    std::int32_t count = 0;
    X x{};
    Y y{};
  };
  struct DemoEntry {
    std::int32_t count = 0;                           // samples announced by the demonstration
    std::map<std::int32_t, std::pair<X, Y>> samples;  // by index
  };

  void run();
  void process(std::vector<Item>& batch);
  std::unique_ptr<Model> build_model();  // from demos_map_, in id and index order
  void publish(std::unique_ptr<Model> fresh);
  void free_retired();
  void free_model(Model* m);
  void update_gauges();

  //! Position within store::Plausibility and speed within max_sample_speed_; else the reason.
  const char* implausible_reason(const X& x, const Y& y) const;
  bool submit(const Item& item);

  Options options_;
  std::size_t max_pending_;
  double max_sample_speed_;  //!< [m/s] stored and arriving samples faster than this are left out
  store::Plausibility bounds_;
  std::vector<std::string> warnings_;

  // Submission queue (producers: LCM callbacks; consumer: the learner thread).
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::vector<Item> queue_;
  bool stop_requested_ = false;
  std::int64_t submitted_ = 0;  // guarded by mu_
  std::int64_t processed_ = 0;  // guarded by mu_
  std::thread thread_;

  // Learner-thread state.
  std::vector<std::unique_ptr<Model>> models_;  // every live model (at most 3)
  Model* writer_ = nullptr;                     // newest model; samples go here
  std::map<std::int64_t, DemoEntry> demos_map_;
  std::set<std::int64_t> deleted_;  // forgotten ids (bounded, oldest dropped)
  std::deque<std::int64_t> deleted_order_;

  // Hand-over to the control thread.
  std::atomic<Model*> pending_{nullptr};  // fresh model not yet taken over
  std::atomic<Model*> retired_{nullptr};  // model given up by the control thread, to free
  Model* control_ = nullptr;              // control thread's model
  bool swapped_ = false;

  // Gauges and counters (written by the learner thread, or under mu_ for queue_full).
  std::atomic<std::int64_t> store_size_{0};
  std::atomic<std::int64_t> demos_{0};
  std::atomic<std::int64_t> inserted_{0}, duplicates_{0}, count_mismatch_{0}, late_{0}, model_refused_{0},
      queue_full_{0}, deletions_{0}, unknown_deletions_{0}, rebuilds_{0}, swaps_{0}, errors_{0}, implausible_{0};
};

}  // namespace ilogmr::controller
