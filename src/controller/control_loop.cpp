// The controller's control loop: start/stop of the threads, the fixed-rate and lockstep loops,
// and the tick.
#include "controller/control_loop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "controller/alloc_counter.hpp"
#include "controller/realtime.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/stream_order.hpp"
#include "protocol/udpm_port.hpp"

namespace ilogmr::controller {

namespace {

constexpr std::size_t kWindowCapacity = 8192;  // ticks kept per status window for the p99

// The status's PREDICTION_* constants are ilogmr::Status's values.
static_assert(controller_status_t::PREDICTION_OK == static_cast<int>(Status::kOk) &&
                  controller_status_t::PREDICTION_EMPTY_STORE == static_cast<int>(Status::kEmptyStore) &&
                  controller_status_t::PREDICTION_INVALID_INPUT == static_cast<int>(Status::kInvalidInput) &&
                  controller_status_t::PREDICTION_STORE_FULL == static_cast<int>(Status::kStoreFull) &&
                  controller_status_t::PREDICTION_NUMERICAL_FAILURE == static_cast<int>(Status::kNumericalFailure),
              "controller_status_t.lcm's PREDICTION_* constants follow ilogmr::Status");

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

std::int64_t thread_cpu_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The controller builds task_command_t and publishes the arm's as velocity_command_t: one meaning.
static_assert(int{task_command_t::FLAG_VALID} == int{velocity_command_t::FLAG_VALID} &&
                  int{task_command_t::FLAG_STALE} == int{velocity_command_t::FLAG_STALE} &&
                  int{task_command_t::FLAG_CLAMPED} == int{velocity_command_t::FLAG_CLAMPED} &&
                  int{task_command_t::FLAG_NO_DATA} == int{velocity_command_t::FLAG_NO_DATA} &&
                  int{task_command_t::FLAG_TEACHER} == int{velocity_command_t::FLAG_TEACHER} &&
                  int{task_command_t::FLAG_SHUTDOWN} == int{velocity_command_t::FLAG_SHUTDOWN},
              "task_command_t.lcm's FLAG_* are velocity_command_t.lcm's");

ControllerConfig validated(const ControllerConfig& c) {
  c.validate();
  return c;
}

}  // namespace

std::string RunSummary::to_string() const {
  std::ostringstream os;
  os << "ticks " << ticks << ", overruns " << overruns << ", predictions " << predictions << " (failed "
     << prediction_failures << "), stale ticks " << stale_ticks << "\n";
  os << "tick compute [us]: p50 " << compute.p50_us << ", p99 " << compute.p99_us << ", max " << compute.max_us
     << " over " << compute.count << " ticks\n";
  os << "control thread CPU " << control_cpu_s << " s";
  if (ticks > 0) os << " (" << control_cpu_s * 1e6 / static_cast<double>(ticks) << " us per tick, all included)";
  os << "\n";
  os << "tick_allocations " << tick_allocations << "\n";
  os << "commands published " << io.commands_published << " (queued " << commands_queued << ", dropped "
     << commands_dropped << ", publish failures " << io.publish_failures << "), clamped " << clamped << "\n";
  os << "states admitted " << io.states << "; rejected: decode " << io.rejected[1] << ", nonfinite " << io.rejected[2]
     << ", size " << io.rejected[3] << ", out_of_order " << io.rejected[4] << ", repeated " << io.rejected[5]
     << "; source restarts followed " << io.resyncs << "\n";
  os << "samples: inserted " << learner.inserted << ", duplicates " << learner.duplicates << ", count mismatch "
     << learner.count_mismatch << ", late " << learner.late << ", refused by model " << learner.model_refused
     << ", queue full " << learner.queue_full << ", implausible " << learner.implausible << "; deletions "
     << learner.deletions << " (unknown " << learner.unknown_deletions << "), rebuilds " << learner.rebuilds
     << ", learner errors " << learner.errors << "\n";
  os << "samples refused on arrival: implausible " << io.rejected_implausible << ", too fast " << io.rejected_too_fast
     << ", not committed " << io.rejected_uncommitted << ", over the learning rate " << io.rejected_rate
     << "; COMMITTED " << io.commits_announced << " (refused " << io.rejected_events << "); teach timeouts "
     << io.teach_timeouts << "; stopped for another controller " << io.other_controller_stops << "\n";
  os << "I/O: callback errors " << io.callback_errors << ", LCM errors " << io.lcm_errors << ", lockstep waits "
     << io.backpressure_waits << ", states dropped at stop " << io.states_dropped << "\n";
  os << "model: " << store_size << " samples, " << demos << " demonstrations";
  return os.str();
}

Controller::Controller(const ControllerConfig& config, std::vector<Demo> demos)
    : config_(validated(config)),
      limits_(config_.effective_limits()),
      ex_(std::make_unique<Exchange>()),
      learner_(std::make_unique<Learner>(config_.model, std::move(demos),
                                         static_cast<std::size_t>(config_.max_pending_samples),
                                         config_.max_sample_speed_factor * config_.limits.max_speed)),
      watchdog_(config_.watchdog_timeout_us()),
      window_(kWindowCapacity),
      histogram_(1.0, 50000.0) {
  ex_->mode.store(config_.initial_mode);
  io_ = std::make_unique<IoThread>(config_, *ex_, *learner_);
  for (const std::string& w : learner_->warnings()) warnings_.push_back(w);  // stored samples left out
  status_period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / config_.status_hz));
}

Controller::~Controller() { stop(); }

void Controller::start() {
  if (running_ || stopped_) throw std::logic_error("Controller::start: already started");
  require_udpm_port_free(config_.url);  // LCM 1.3.1 would open a taken port and never receive
  owned_input_ = std::make_unique<lcm::LCM>(config_.url);
  if (!owned_input_->good()) throw std::runtime_error("cannot open LCM URL '" + config_.url + "'");
  lcm::LCM* output = owned_input_.get();
  if (!config_.output_url.empty()) {
    owned_output_ = std::make_unique<lcm::LCM>(config_.output_url);
    if (!owned_output_->good()) throw std::runtime_error("cannot open LCM output URL '" + config_.output_url + "'");
    output = owned_output_.get();
  }
  start_threads(*owned_input_, *output, true);
}

void Controller::start(lcm::LCM& shared, bool handle_input) {
  if (running_ || stopped_) throw std::logic_error("Controller::start: already started");
  if (!shared.good()) throw std::runtime_error("Controller::start: the LCM instance is not good()");
  lcm::LCM* output = &shared;
  if (!config_.output_url.empty()) {
    owned_output_ = std::make_unique<lcm::LCM>(config_.output_url);
    if (!owned_output_->good()) throw std::runtime_error("cannot open LCM output URL '" + config_.output_url + "'");
    output = owned_output_.get();
  }
  start_threads(shared, *output, handle_input);
}

void Controller::start_threads(lcm::LCM& input, lcm::LCM& output, bool handle_input) {
  if (config_.mlockall) {
    const std::string w = lock_memory();
    (w.empty() ? notes_ : warnings_).push_back(w.empty() ? "memory locked (mlockall)" : w);
  }
  learner_->start();
  next_status_ns_ = monotonic_ns() + status_period_ns_;
  control_thread_ = std::thread([this] { control_main(); });
  if (config_.sched_fifo > 0) {
    const std::string w = set_fifo_priority(control_thread_.native_handle(), config_.sched_fifo);
    (w.empty() ? notes_ : warnings_)
        .push_back(w.empty() ? "control thread runs SCHED_FIFO priority " + std::to_string(config_.sched_fifo) : w);
  }
  try {
    io_->start(input, output, handle_input);
  } catch (...) {  // e.g. the subscriptions failed: nothing may be left running
    stop_control_.store(true, std::memory_order_release);
    ex_->control_wakeup.post();
    control_thread_.join();
    learner_->stop();
    throw;
  }
  running_ = true;
}

void Controller::stop() {
  if (!running_) return;
  stop_control_.store(true, std::memory_order_release);
  ex_->control_wakeup.post();
  control_thread_.join();  // queues the final command and status, sets control_done
  io_->unsubscribe();      // no callback runs after this
  io_->join();             // publishes what the control thread queued
  learner_->stop();
  owned_output_.reset();
  owned_input_.reset();
  running_ = false;
  stopped_ = true;
}

RunSummary Controller::summary() const {
  RunSummary s;
  s.ticks = ticks_.load(std::memory_order_relaxed);
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.predictions = predictions_.load(std::memory_order_relaxed);
  s.prediction_failures = prediction_failures_.load(std::memory_order_relaxed);
  s.commands_queued = commands_queued_.load(std::memory_order_relaxed);
  s.commands_dropped = commands_dropped_.load(std::memory_order_relaxed);
  s.clamped = clamped_.load(std::memory_order_relaxed);
  s.stale_ticks = stale_ticks_.load(std::memory_order_relaxed);
  s.tick_allocations = alloc::tick_allocations();
  if (stopped_) {
    s.compute = final_compute_;
    s.control_cpu_s = control_cpu_s_;
  }
  s.io = io_->counts();
  s.learner = learner_->counts();
  s.store_size = learner_->store_size();
  s.demos = learner_->demos();
  s.shutdown_command = shutdown_command_.load(std::memory_order_relaxed);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Control thread.

void Controller::control_main() {
  const std::int64_t cpu0 = thread_cpu_ns();
  warm_up();
  if (config_.lockstep) {
    run_lockstep();
  } else {
    run_fixed_rate();
  }
  control_cpu_s_ = static_cast<double>(thread_cpu_ns() - cpu0) * 1e-9;
  finish_control();
}

// One throwaway prediction at a stored state before the first tick: a process's first prediction
// otherwise also pays for its code's first page faults, lazy symbol binding and cold caches (in
// tools/runner/EXPERIMENTS.md, 2026-12-24, the first episode of each controller had the run's
// worst ticks). The model's memory is forgotten after it, so no answer depends on it (a new
// episode forgets it again anyway). Not a tick: nothing is counted or published.
void Controller::warm_up() {
  Model* model = learner_->control_model();
  std::array<double, kMaxStateDim> x{};
  if (model == nullptr || model->size() == 0 || !model->sample(model->size() - 1, x.data(), nullptr)) return;
  model->predict(x.data(), prediction_);  // each tick's prediction overwrites it
  model->reset_warm_start();
}

void Controller::run_fixed_rate() {
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / config_.rate_hz));
  std::int64_t next = monotonic_ns() + period_ns;
  std::uint64_t last_version = 0;
  StateSlot slot;
  while (!stop_control_.load(std::memory_order_acquire)) {
    sleep_until_ns(next);
    if (stop_control_.load(std::memory_order_acquire)) break;
    {
      alloc::TickScope scope;  // everything from here to the next sleep must not allocate
      const std::int64_t now_ns = monotonic_ns();
      std::uint64_t version = 0;
      const bool fresh = ex_->latest_state.read(slot, &version) && version != last_version;
      if (fresh) last_version = version;
      tick(fresh ? &slot : nullptr, now_ns / 1000, ex_->mode.load(std::memory_order_relaxed));
      next += period_ns;
      const std::int64_t after = monotonic_ns();
      if (after > next) {  // the tick ended after the next deadline: skip the missed ones
        const std::int64_t missed = (after - next) / period_ns + 1;
        overruns_.fetch_add(missed, std::memory_order_relaxed);
        next += missed * period_ns;
      }
      maybe_snapshot_status(after, false);
      if (ex_->input_ended.load(std::memory_order_acquire)) finished_.store(true, std::memory_order_release);
    }
  }
}

// Lockstep: one tick per state, in order; the answer to a state depends only on the stream (its
// states, their episodes, seq and clock), never on when the states arrive, so that a run is
// reproducible bit for bit on any machine, however loaded. A lockstep source waits for the answer
// to each state, so a pause between two states is the source (or the machine) being slow, not the
// arm moving unobserved: there is no stream time in which the controller could be stale. A gap
// in the stream itself shows in the states (a new episode, a seq or clock that does not continue:
// tick() forgets the model's memory then). The wall clock still watches for a stream that stops
// (a source that died): after the watchdog timeout without a state, a watchdog tick publishes a
// zero FLAG_STALE command (state_seq -1, which answers no state: a lockstep simulator applies only
// the answer to its latest state) and the status says stale; unlike at fixed rate this leaves the
// model's memory alone, so the next state gets the answer it would have got without the pause.
void Controller::run_lockstep() {
  const std::int64_t timeout_ns = config_.watchdog_timeout_us() * 1000;
  std::int64_t next_stale_ns = monotonic_ns() + timeout_ns;
  StateSlot slot;
  while (!stop_control_.load(std::memory_order_acquire)) {
    ex_->control_wakeup.wait_until(std::min(next_stale_ns, next_status_ns_));
    alloc::TickScope scope;
    bool ticked = false;
    while (!stop_control_.load(std::memory_order_relaxed) && ex_->state_queue.pop(slot)) {
      tick(&slot, monotonic_ns() / 1000, slot.mode);
      ticked = true;
    }
    std::int64_t now_ns = monotonic_ns();
    if (ticked) {
      next_stale_ns = watchdog_.last_arrival_us() * 1000 + timeout_ns;
    } else if (now_ns >= next_stale_ns) {  // no state within the timeout: a watchdog tick
      tick(nullptr, now_ns / 1000, ex_->mode.load(std::memory_order_relaxed));
      now_ns = monotonic_ns();
      next_stale_ns = now_ns + timeout_ns;
    }
    if (ex_->input_ended.load(std::memory_order_acquire) && ex_->state_queue.size() == 0) {
      finished_.store(true, std::memory_order_release);
    }
    maybe_snapshot_status(now_ns, false);
  }
}

void Controller::tick(const StateSlot* fresh, std::int64_t now_us, std::int32_t mode) {
  const std::int64_t t0 = monotonic_ns();
  Model* model = learner_->control_model();
  if (learner_->swapped()) reset_warm_start_ = true;
  // The model's memory (warm-start mixtures, E_f memory) belongs to one episode of one stream: it
  // is forgotten at the first state, a new episode, a new stream (the source restarted or was
  // renumbered: a state that does not continue the previous one, protocol/stream_order.hpp), a
  // switch into REPRODUCE and a new model. At fixed rate also when the watchdog fires, as the arm
  // may have been moved while no state came. In lockstep, not then: see run_lockstep().
  if (fresh != nullptr) {
    if (!have_state_ || fresh->state.episode_id != state_.episode_id ||
        protocol::stream_order({state_.seq, state_.utime}, fresh->state.seq, fresh->state.utime) !=
            protocol::Order::kNext) {
      reset_warm_start_ = true;
    }
    state_ = fresh->state;
    if (config_.generic) positions_ = fresh->positions;
    have_state_ = true;
    // Lockstep: a state is fresh when its tick runs (a replay may queue many at once).
    watchdog_.feed(config_.lockstep ? now_us : fresh->arrival_us);
  }
  const bool stale = watchdog_.stale(now_us);
  if (stale && !was_stale_ && !config_.lockstep) reset_warm_start_ = true;
  was_stale_ = stale;
  if (mode != last_mode_) {
    if (mode == controller_mode_t::REPRODUCE) reset_warm_start_ = true;
    // Leaving REPRODUCE for IDLE (a request, or another controller heard commanding the arm): one
    // zero command, then silence, so the arm keeps no velocity. (TEACH: the demonstrator drives.)
    if (last_mode_ == controller_mode_t::REPRODUCE && mode == controller_mode_t::IDLE) queue_stop_command();
    last_mode_ = mode;
  }
  if (stale) stale_ticks_.fetch_add(1, std::memory_order_relaxed);

  if (mode == controller_mode_t::REPRODUCE) {
    task_command_t cmd{};
    cmd.dim = config_.command_dim();
    cmd.state_seq = -1;
    if (stale) {
      cmd.flags = task_command_t::FLAG_STALE;
      cmd.utime = wall_utime();
    } else {
      if (reset_warm_start_) {
        model->reset_warm_start();
        reset_warm_start_ = false;
        episode_max_us_ = 0.0;  // a new episode of the model: its first prediction is a cold start
        episode_cpu_max_us_ = 0.0;
        in_episode_ = true;
      }
      predict_command(*model, cmd);
      cmd.state_seq = state_.seq;
      // Lockstep: stamped with the answered state's clock, so a replay gives identical bytes.
      cmd.utime = config_.lockstep ? state_.utime : wall_utime();
    }
    if (ex_->commands.push(cmd)) {
      commands_queued_.fetch_add(1, std::memory_order_relaxed);
    } else {
      commands_dropped_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (config_.debug_allocate_in_tick) alloc::debug_allocate(64);

  const double compute_us = static_cast<double>(monotonic_ns() - t0) * 1e-3;
  if (in_episode_) episode_max_us_ = std::max(episode_max_us_, compute_us);
  window_.add(compute_us);
  histogram_.add(compute_us);
  ticks_.fetch_add(1, std::memory_order_relaxed);
  // One non-blocking write(2): the I/O thread publishes the command now rather than at its
  // next poll timeout.
  if (mode == controller_mode_t::REPRODUCE) ex_->io_wakeup.notify();
}

// The prediction for the newest state, limited, into cmd (velocity, covariance, flags). The arm's
// x from arm::make_state and its limits by apply_limits, exactly as before the generic path; a
// task space's x from TaskSpace::make_state of the state's points, the limits on its controlled point.
void Controller::predict_command(Model& model, task_command_t& cmd) {
  const int dim = cmd.dim;
  const double* x = nullptr;
  std::array<double, arm::kStateDim> arm_x{};
  if (config_.generic) {
    config_.space.make_state(positions_.data(), x_.data());
    x = x_.data();
  } else {
    arm_x = arm::make_state(state_.hand, state_.start, state_.object);
    x = arm_x.data();
  }
  const std::int64_t cpu0 = thread_cpu_ns();
  const Status status = model.predict(x, prediction_);
  episode_cpu_max_us_ = std::max(episode_cpu_max_us_, static_cast<double>(thread_cpu_ns() - cpu0) * 1e-3);
  predictions_.fetch_add(1, std::memory_order_relaxed);
  double v[3] = {0.0, 0.0, 0.0};
  const bool usable = status == Status::kOk && all_finite(prediction_.mean.data(), dim) &&
                      all_finite(prediction_.covariance.data(), dim * dim);
  last_prediction_status_ = usable                  ? controller_status_t::PREDICTION_OK
                            : status == Status::kOk ? controller_status_t::PREDICTION_NONFINITE_OUTPUT
                                                    : static_cast<std::int32_t>(status);
  if (usable) {
    for (int i = 0; i < dim; ++i) v[i] = prediction_.mean[static_cast<std::size_t>(i)];
    // Prediction::covariance holds the row-major output_dim x output_dim matrix first.
    for (int i = 0; i < dim * dim; ++i) cmd.covariance[i] = prediction_.covariance[static_cast<std::size_t>(i)];
    cmd.flags = task_command_t::FLAG_VALID;
    last_num_framings_ = std::min(prediction_.num_framings, kMaxFramings);
    for (int f = 0; f < last_num_framings_; ++f) {
      last_weight_[f] = prediction_.framings[static_cast<std::size_t>(f)].weight;
      last_error_[f] = prediction_.framings[static_cast<std::size_t>(f)].error;
    }
  } else if (status == Status::kEmptyStore) {
    cmd.flags = task_command_t::FLAG_NO_DATA;
  } else {
    prediction_failures_.fetch_add(1, std::memory_order_relaxed);  // zero, without FLAG_VALID
    last_failure_ = last_prediction_status_;
  }
  const LimitReport limited =
      config_.generic
          ? apply_limits_nd(limits_, dim,
                            positions_.data() + static_cast<std::ptrdiff_t>(config_.space.controlled * dim), v)
          : apply_limits(limits_, state_.hand, v);
  if (limited.nonfinite) {
    cmd.flags &= ~task_command_t::FLAG_VALID;
    for (double& c : cmd.covariance) c = 0.0;
  }
  if (limited.clamped()) {
    cmd.flags |= task_command_t::FLAG_CLAMPED;
    clamped_.fetch_add(1, std::memory_order_relaxed);
  }
  for (int i = 0; i < dim; ++i) cmd.velocity[i] = v[i];
}

void Controller::maybe_snapshot_status(std::int64_t now_ns, bool force) {
  if (!force && now_ns < next_status_ns_) return;
  next_status_ns_ += status_period_ns_;
  if (next_status_ns_ <= now_ns) next_status_ns_ = now_ns + status_period_ns_;
  const TickSummary w = window_.take();
  controller_status_t st{};
  st.mode = ex_->mode.load(std::memory_order_relaxed);
  st.stale = watchdog_.stale(now_ns / 1000) ? 1 : 0;
  st.ticks = ticks_.load(std::memory_order_relaxed);
  st.overruns = overruns_.load(std::memory_order_relaxed);
  st.tick_compute_us = static_cast<std::int32_t>(std::lround(w.last_us));
  st.tick_compute_p99_us = static_cast<std::int32_t>(std::lround(w.p99_us));
  st.tick_compute_max_us = static_cast<std::int32_t>(std::lround(w.max_us));
  st.tick_compute_episode_max_us = static_cast<std::int32_t>(std::lround(episode_max_us_));
  st.tick_cpu_episode_max_us = static_cast<std::int32_t>(std::lround(episode_cpu_max_us_));
  st.tick_allocations = alloc::tick_allocations();
  st.num_framings = last_num_framings_;
  static_assert(std::extent_v<decltype(st.framing_weight)> == kMaxFramings &&
                    std::extent_v<decltype(st.framing_error)> == kMaxFramings,
                "one status entry per framing");
  for (int f = 0; f < kMaxFramings; ++f) {
    st.framing_weight[f] = f < last_num_framings_ ? last_weight_[f] : 0.0;
    st.framing_error[f] = f < last_num_framings_ ? last_error_[f] : 0.0;
  }
  st.clamped = clamped_.load(std::memory_order_relaxed);
  st.prediction_failures = prediction_failures_.load(std::memory_order_relaxed);
  st.last_prediction_status = last_prediction_status_;
  st.last_failure = last_failure_;
  ex_->status.write(st);  // the I/O thread adds the message counts and the model size
  ex_->io_wakeup.notify();
}

void Controller::queue_stop_command() {
  task_command_t cmd{};
  cmd.dim = config_.command_dim();
  cmd.state_seq = -1;
  cmd.flags = task_command_t::FLAG_SHUTDOWN;
  cmd.utime = config_.lockstep && have_state_ ? state_.utime : wall_utime();
  if (ex_->commands.push(cmd)) {
    commands_queued_.fetch_add(1, std::memory_order_relaxed);
  } else {
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  ex_->io_wakeup.notify();
}

void Controller::finish_control() {
  // The final zero command: the arm must not keep a velocity from a controller that is gone. Not
  // in teach mode, where a demonstrator drives the arm.
  const std::int32_t mode = ex_->mode.load(std::memory_order_relaxed);
  if (mode != controller_mode_t::TEACH) {
    task_command_t cmd{};
    cmd.dim = config_.command_dim();
    cmd.state_seq = -1;
    cmd.flags = task_command_t::FLAG_SHUTDOWN;
    cmd.utime = config_.lockstep && have_state_ ? state_.utime : wall_utime();
    while (!ex_->commands.push(cmd)) {  // make room: the I/O thread is still publishing
      ex_->io_wakeup.notify();
      std::this_thread::yield();
    }
    commands_queued_.fetch_add(1, std::memory_order_relaxed);
    shutdown_command_.store(true, std::memory_order_relaxed);
  }
  maybe_snapshot_status(monotonic_ns(), true);
  final_compute_ = histogram_.summary();
  ex_->control_done.store(true, std::memory_order_release);
  ex_->io_wakeup.notify();
}

}  // namespace ilogmr::controller
