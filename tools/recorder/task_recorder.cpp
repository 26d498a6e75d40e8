#include "recorder/task_recorder.hpp"

#include <cmath>
#include <exception>

#include "ilogmr/demo_event_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"
#include "recorder/recorder.hpp"

namespace ilogmr::recorder {

TaskRecorder::TaskRecorder(lcm::LCM& lcm, store::DemoStore& store, task::TaskSpace space, TaskRecorderOptions options)
    : lcm_(lcm), store_(store), space_(std::move(space)), options_(std::move(options)) {
  if (options_.instance_id == 0) options_.instance_id = draw_instance_id();
  subs_.push_back(lcm_.subscribe(channels::kDemoEvent, &TaskRecorder::on_event, this));
  subs_.push_back(lcm_.subscribe(channels::kTaskState, &TaskRecorder::on_state, this));
  for (auto* s : subs_)
    if (s != nullptr) s->setQueueCapacity(10'000);
}

TaskRecorder::~TaskRecorder() {
  for (auto* s : subs_)
    if (s != nullptr) lcm_.unsubscribe(s);
}

void TaskRecorder::refuse(const std::string& why) {
  ++stats_.refused;
  if (options_.log) options_.log("recorder: demonstration refused: " + why);
}

void TaskRecorder::on_event(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  demo_event_t e{};
  if (!decode_exact(rbuf->data, rbuf->data_size, e)) return;
  if (e.type == demo_event_t::BEGIN) {
    if (collecting_) ++stats_.cancelled;
    collecting_ = true;
    utimes_.clear();
    positions_.clear();
  } else if (e.type == demo_event_t::CANCEL && collecting_) {
    collecting_ = false;
    ++stats_.cancelled;
  } else if (e.type == demo_event_t::END && collecting_) {
    collecting_ = false;
    finish();
  }
}

void TaskRecorder::on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  task_state_t s{};
  const int dim = space_.dim;
  const int points = static_cast<int>(space_.points.size());
  bool ok = decode_exact(rbuf->data, rbuf->data_size, s) && s.dim == dim && s.num_points == points && s.seq > last_seq_;
  for (int i = 0; ok && i < points; ++i) ok = s.valid[i] != 0;
  for (int i = 0; ok && i < dim * points; ++i) ok = bounds_.position(s.position[i]);
  if (!ok) {
    ++stats_.rejected_state;
    return;
  }
  last_seq_ = s.seq;
  ++stats_.states;
  if (!collecting_) {
    episode_ = s.episode_id;
    return;
  }
  if (!utimes_.empty() && s.episode_id != episode_) {  // the scene changed under the demonstration
    collecting_ = false;
    return refuse("the scene was reset during it");
  }
  episode_ = s.episode_id;
  utimes_.push_back(s.utime);
  positions_.emplace_back(s.position, s.position + dim * points);
  if (utimes_.size() > options_.max_samples + 1) {
    collecting_ = false;
    refuse("longer than " + std::to_string(options_.max_samples) + " samples");
  }
}

// Each state but the last is a sample; its velocity the controlled point's step to the next state.
void TaskRecorder::finish() {
  if (utimes_.size() < 2) return refuse("fewer than 2 states");
  const auto dim = static_cast<std::size_t>(space_.dim);
  const std::size_t ctl = static_cast<std::size_t>(space_.controlled) * dim;
  store::PendingPointDemo demo;
  demo.source = options_.source;
  for (std::size_t i = 0; i + 1 < utimes_.size(); ++i) {
    const std::int64_t dt_us = utimes_[i + 1] - utimes_[i];
    if (!bounds_.step(dt_us)) return refuse("a step of " + std::to_string(dt_us) + " us between states");
    store::PointSample p;
    p.utime = utimes_[i];
    p.position = positions_[i];
    for (std::size_t c = 0; c < dim; ++c)
      p.velocity[c] = (positions_[i + 1][ctl + c] - positions_[i][ctl + c]) / (static_cast<double>(dt_us) * 1e-6);
    demo.samples.push_back(std::move(p));
  }
  std::int64_t id = -1;
  try {
    id = store_.commit_points({demo}).front();
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
  ++stats_.committed;
  if (options_.publish) {
    stats_.samples_published +=
        publish_point_samples(lcm_, id, space_, demo.samples, options_.publish_rate_hz, options_.instance_id);
  }
  if (options_.log) {
    options_.log("recorder: demonstration " + std::to_string(id) +
                 " committed: " + std::to_string(demo.samples.size()) + " samples (" + store_.path() + ")" +
                 (options_.publish ? "; samples published on ILOGMR_TASK_SAMPLE" : ""));
  }
}

}  // namespace ilogmr::recorder
