#include "recorder/recorder.hpp"

#include "ilogmr/task_sample_t.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "ilogmr/arm_state_t.hpp"
#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/demo_sample_t.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/channels.hpp"
#include "protocol/clock.hpp"
#include "protocol/lcm_codec.hpp"
#include "protocol/stream_order.hpp"

namespace ilogmr::recorder {
namespace {

constexpr std::size_t kMaxQueuedDemos = 64;
constexpr int kQueueCapacity = 10'000;  // [messages] per subscription

bool finite_state(const arm_state_t& s) {
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(s.hand[i]) || !std::isfinite(s.hand_velocity[i]) || !std::isfinite(s.start[i]) ||
        !std::isfinite(s.object[i])) {
      return false;
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.joint_angle[i]) || !std::isfinite(s.joint_velocity[i])) return false;
  }
  return true;
}

// Positions within the bounds: anything else is not an arm's state (the clock is checked by the
// stream rule, protocol/stream_order.hpp).
bool plausible_state(const arm_state_t& s, const store::Plausibility& bounds) {
  for (int i = 0; i < 2; ++i) {
    if (!bounds.position(s.hand[i]) || !bounds.position(s.start[i]) || !bounds.position(s.object[i])) return false;
  }
  return true;
}

}  // namespace

std::int64_t draw_instance_id() {
  std::random_device rd;
  std::uint64_t v = 0;
  while (v == 0) v = (static_cast<std::uint64_t>(rd()) << 32) ^ static_cast<std::uint64_t>(rd());
  return static_cast<std::int64_t>(v);
}

Recorder::Recorder(lcm::LCM& lcm, store::DemoStore& store, RecorderOptions options)
    : lcm_(lcm), store_(store), options_(std::move(options)) {
  if (options_.max_samples < 2) throw std::invalid_argument("RecorderOptions::max_samples must be >= 2");
  if (!(options_.publish_rate_hz >= 0.0)) throw std::invalid_argument("RecorderOptions::publish_rate_hz must be >= 0");
  if (store_.read_only()) throw std::invalid_argument("Recorder needs a writable store: " + store_.path());
  if (!(options_.demo_timeout_s >= 0.0)) throw std::invalid_argument("RecorderOptions::demo_timeout_s must be >= 0");
  if (options_.instance_id == 0) options_.instance_id = draw_instance_id();
  subs_.push_back(lcm_.subscribeFunction(
      channels::kDemoEvent,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Recorder* self) {
        self->on_event(rbuf->data, rbuf->data_size);
      },
      this));
  subs_.push_back(lcm_.subscribeFunction(
      channels::kState,
      +[](const lcm::ReceiveBuffer* rbuf, const std::string&, Recorder* self) {
        self->on_state(rbuf->data, rbuf->data_size);
      },
      this));
  // LCM drops messages beyond a subscription's queue capacity (default 30) when the handling
  // thread falls behind; every state of a demonstration and every event matters here.
  for (lcm::Subscription* sub : subs_) {
    if (sub == nullptr) {
      for (lcm::Subscription* s : subs_)
        if (s != nullptr) lcm_.unsubscribe(s);
      throw std::runtime_error("Recorder: LCM subscribe failed (see the LCM message above)");
    }
    sub->setQueueCapacity(kQueueCapacity);
  }
  writer_ = std::thread([this] { writer_loop(); });
}

Recorder::~Recorder() {
  for (lcm::Subscription* s : subs_) lcm_.unsubscribe(s);
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
}

void Recorder::log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

void Recorder::set_on_commit(std::function<void(const CommitReport&)> f) {
  std::lock_guard<std::mutex> lock(mu_);
  on_commit_ = std::move(f);
}

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

bool Recorder::collecting() const { return collecting_; }

void Recorder::poll() noexcept {
  try {
    if (!collecting_ || options_.demo_timeout_s <= 0.0) return;
    const std::chrono::duration<double> open = std::chrono::steady_clock::now() - begin_time_;
    if (open.count() < options_.demo_timeout_s) return;
    char why[128];
    std::snprintf(why, sizeof why, "no END within %g s of its BEGIN (the demonstrator is gone?)",
                  options_.demo_timeout_s);
    drop_demo(&RecorderStats::timed_out, why);
  } catch (...) {
    collecting_ = false;
    current_.clear();
  }
}

void Recorder::drop_demo(std::int64_t RecorderStats::*counter, const std::string& why) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++(stats_.*counter);
  }
  collecting_ = false;
  overflowed_ = false;
  current_.clear();
  if (!why.empty()) log("recorder: demonstration dropped: " + why);
}

void Recorder::on_event(const void* data, std::int64_t size) noexcept {
  try {
    demo_event_t e{};
    if (!decode_exact(data, size, e)) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.rejected_decode;
      return;
    }
    switch (e.type) {
      case demo_event_t::BEGIN:
        if (collecting_) drop_demo(&RecorderStats::cancelled, "a new BEGIN arrived before END");
        collecting_ = true;
        overflowed_ = false;
        current_.clear();
        begin_time_ = std::chrono::steady_clock::now();
        break;
      case demo_event_t::END:
        if (!collecting_) {
          std::lock_guard<std::mutex> lock(mu_);
          ++stats_.end_without_begin;
          return;
        }
        finish_demo();
        break;
      case demo_event_t::CANCEL:
        if (!collecting_) {
          std::lock_guard<std::mutex> lock(mu_);
          ++stats_.end_without_begin;
          return;
        }
        drop_demo(&RecorderStats::cancelled, "");
        log("recorder: demonstration cancelled");
        break;
      case demo_event_t::DELETED:
      case demo_event_t::COMMITTED: break;  // announcements for controllers
      default: {
        std::lock_guard<std::mutex> lock(mu_);
        ++stats_.rejected_size;
      }
    }
  } catch (...) {
    // Never let an exception cross the LCM callback; drop what is in progress.
    collecting_ = false;
    current_.clear();
  }
}

void Recorder::on_state(const void* data, std::int64_t size) noexcept {
  try {
    arm_state_t s{};
    if (!decode_exact(data, size, s)) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.rejected_decode;
      return;
    }
    if (!finite_state(s)) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.rejected_nonfinite;
      return;
    }
    if (!plausible_state(s, options_.bounds)) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.rejected_implausible;
      return;
    }
    if (s.num_joints < 0 || s.num_joints > 3) {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.rejected_size;
      return;
    }
    // The stream rule the controller applies too (protocol/stream_order.hpp): seq and clock both
    // increase, the clock is not negative, no leap. The recorder compares the clock with the
    // demonstration's last sample (outside a demonstration only its sign and the seq).
    const bool have_clock = collecting_ && !overflowed_ && !current_.empty();
    const protocol::StreamPoint newest{have_seq_ ? last_seq_ : 0, have_clock ? current_.back().utime : -1};
    const protocol::Order order = have_seq_     ? protocol::stream_order(newest, s.seq, s.utime)
                                  : s.utime < 0 ? protocol::Order::kNegativeClock
                                                : protocol::Order::kNext;
    if (order != protocol::Order::kNext) {
      const bool implausible = order == protocol::Order::kNegativeClock || order == protocol::Order::kJump;
      std::lock_guard<std::mutex> lock(mu_);
      ++(implausible ? stats_.rejected_implausible : stats_.rejected_out_of_order);
      return;
    }
    have_seq_ = true;
    last_seq_ = s.seq;
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.states;
    }
    poll();
    if (!collecting_ || overflowed_) return;
    if (!current_.empty()) {
      if (s.episode_id != episode_) {
        drop_demo(&RecorderStats::refused_scene_change, "the scene was reset during the demonstration");
        return;
      }
      // The stream rule made this utime greater than the last sample's, both >= 0: the
      // difference cannot overflow.
      const Raw& prev = current_.back();
      const double dt = static_cast<double>(s.utime - prev.utime) * 1e-6;
      const double speed = std::hypot(s.hand[0] - prev.hand[0], s.hand[1] - prev.hand[1]) / dt;
      if (!options_.bounds.step(s.utime - prev.utime) || !options_.bounds.speed(speed)) {
        std::lock_guard<std::mutex> lock(mu_);
        ++stats_.rejected_implausible;
        return;
      }
    }
    if (current_.size() >= options_.max_samples + 1) {
      // Bounded memory: refuse the whole demonstration, ignore its states until END/CANCEL.
      overflowed_ = true;
      current_.clear();
      current_.shrink_to_fit();
      log("recorder: demonstration refused: longer than " + std::to_string(options_.max_samples) + " samples");
      std::lock_guard<std::mutex> lock(mu_);
      ++stats_.refused_too_long;
      return;
    }
    episode_ = s.episode_id;
    current_.push_back({s.utime, {s.hand[0], s.hand[1]}, {s.start[0], s.start[1]}, {s.object[0], s.object[1]}});
  } catch (...) {
    collecting_ = false;
    current_.clear();
  }
}

void Recorder::finish_demo() {
  if (overflowed_) {  // already counted and logged
    collecting_ = false;
    overflowed_ = false;
    current_.clear();
    return;
  }
  if (current_.size() < 2) {
    drop_demo(&RecorderStats::refused_too_short,
              "too short (" + std::to_string(current_.size()) + " state(s) between BEGIN and END; need 2)");
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (queue_.size() >= kMaxQueuedDemos) {
      ++stats_.store_failures;
      collecting_ = false;
      current_.clear();
      log("recorder: demonstration NOT stored: " + std::to_string(kMaxQueuedDemos) + " commits already pending");
      return;
    }
    queue_.push_back(Job{std::move(current_)});
  }
  current_ = {};
  collecting_ = false;
  cv_.notify_all();
}

void Recorder::flush() {
  std::unique_lock<std::mutex> lock(mu_);
  idle_cv_.wait(lock, [this] { return queue_.empty() && !busy_; });
}

namespace {

// COMMITTED for a demonstration of `count` samples, twice: a controller that misses the
// announcement refuses every sample of the demonstration.
template <class Buffer>
void announce_committed(lcm::LCM& lcm, Buffer& buf, std::int64_t demo_id, std::size_t count, std::int64_t source_id) {
  demo_event_t committed{};
  committed.utime = wall_utime();
  committed.type = demo_event_t::COMMITTED;
  committed.demo_id = demo_id;
  committed.count = static_cast<std::int32_t>(count);
  committed.source_id = source_id;
  for (int i = 0; i < 2; ++i)
    if (buf.encode(committed)) lcm.publish(channels::kDemoEvent, buf.data(), buf.size());
}

// Paces sample i of a stream begun at t0 to rate_hz (every 32 samples; 0: as fast as possible).
void pace(std::chrono::steady_clock::time_point t0, std::size_t i, double rate_hz) {
  if (rate_hz > 0.0 && i % 32 == 0 && i > 0) {
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(static_cast<double>(i) / rate_hz)));
  }
}

}  // namespace

std::int64_t publish_samples(lcm::LCM& lcm, std::int64_t demo_id, const std::vector<store::Sample>& samples,
                             double rate_hz, std::int64_t source_id) {
  EncodeBuffer<256> buf;
  std::int64_t published = 0;
  announce_committed(lcm, buf, demo_id, samples.size(), source_id);
  const auto t0 = std::chrono::steady_clock::now();
  demo_sample_t m{};
  m.demo_id = demo_id;
  m.count = static_cast<std::int32_t>(samples.size());
  m.source_id = source_id;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    pace(t0, i, rate_hz);
    m.utime = samples[i].utime;
    m.index = static_cast<std::int32_t>(i);
    for (int d = 0; d < 8; ++d) m.state[d] = samples[i].state[static_cast<std::size_t>(d)];
    m.velocity[0] = samples[i].velocity[0];
    m.velocity[1] = samples[i].velocity[1];
    if (buf.encode(m) && lcm.publish(channels::kSample, buf.data(), buf.size()) == 0) ++published;
  }
  return published;
}

std::int64_t publish_point_samples(lcm::LCM& lcm, std::int64_t demo_id, const task::TaskSpace& space,
                                   const std::vector<store::PointSample>& samples, double rate_hz,
                                   std::int64_t source_id) {
  EncodeBuffer<512> buf;
  std::int64_t published = 0;
  announce_committed(lcm, buf, demo_id, samples.size(), source_id);
  const auto t0 = std::chrono::steady_clock::now();
  task_sample_t m{};
  m.demo_id = demo_id;
  m.count = static_cast<std::int32_t>(samples.size());
  m.source_id = source_id;
  m.dim = space.dim;
  m.num_points = static_cast<std::int32_t>(space.points.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    pace(t0, i, rate_hz);
    m.utime = samples[i].utime;
    m.index = static_cast<std::int32_t>(i);
    const std::size_t n = std::min<std::size_t>(samples[i].position.size(), 24);
    for (std::size_t k = 0; k < n; ++k) m.position[k] = samples[i].position[k];
    for (int k = 0; k < 3; ++k) m.velocity[k] = samples[i].velocity[static_cast<std::size_t>(k)];
    if (buf.encode(m) && lcm.publish(channels::kTaskSample, buf.data(), buf.size()) == 0) ++published;
  }
  return published;
}

void Recorder::writer_loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stop_ with nothing left
      job = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
    }
    // Forward differences over the simulation clock: state k -> sample k, the last has none.
    std::vector<store::Sample> samples;
    samples.reserve(job.states.size() - 1);
    for (std::size_t k = 0; k + 1 < job.states.size(); ++k) {
      const Raw& a = job.states[k];
      const Raw& b = job.states[k + 1];
      const double dt = static_cast<double>(b.utime - a.utime) * 1e-6;
      store::Sample s;
      s.utime = a.utime;
      s.state = arm::make_state(a.hand.data(), a.start.data(), a.object.data());
      s.velocity = {(b.hand[0] - a.hand[0]) / dt, (b.hand[1] - a.hand[1]) / dt};
      samples.push_back(s);
    }
    CommitReport report;
    report.num_samples = samples.size();
    report.duration_s = static_cast<double>(job.states.back().utime - job.states.front().utime) * 1e-6;
    bool ok = false;
    try {
      report.demo_id = store_.commit(samples, options_.source);
      ok = true;
    } catch (const std::exception& e) {
      log(std::string("recorder: demonstration NOT stored: ") + e.what());
    }
    std::int64_t published = 0;
    if (ok && options_.publish)
      published = publish_samples(lcm_, report.demo_id, samples, options_.publish_rate_hz, options_.instance_id);
    std::function<void(const CommitReport&)> observer;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (ok) {
        ++stats_.committed;
      } else {
        ++stats_.store_failures;
      }
      stats_.samples_published += published;
      observer = on_commit_;
    }
    if (ok) {
      char line[256];
      std::snprintf(line, sizeof line, "recorder: demonstration %lld committed: %zu samples, %.2f s (%s)%s",
                    static_cast<long long>(report.demo_id), report.num_samples, report.duration_s,
                    store_.path().c_str(), options_.publish ? "; samples published on ILOGMR_SAMPLE" : "");
      log(line);
      if (observer) observer(report);
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      busy_ = false;
    }
    idle_cv_.notify_all();
  }
}

}  // namespace ilogmr::recorder
