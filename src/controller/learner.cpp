#include "controller/learner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ilogmr::controller {

namespace {
constexpr std::size_t kMaxDeletedRemembered = 4096;
}

Learner::Learner(const Options& options, std::vector<Demo> demos, std::size_t max_pending, double max_sample_speed)
    : options_(options), max_pending_(max_pending), max_sample_speed_(max_sample_speed) {
  const auto sx = static_cast<std::size_t>(options_.state_dim), sy = static_cast<std::size_t>(options_.output_dim);
  for (auto& d : demos) {
    DemoEntry& e = demos_map_[d.id];
    if (!e.samples.empty()) throw std::runtime_error("demonstration " + std::to_string(d.id) + " appears twice");
    const std::size_t n = d.samples.empty() ? d.xs.size() / sx : d.samples.size();
    if (d.samples.empty() && (d.xs.size() != n * sx || d.ys.size() != n * sy)) {
      throw std::runtime_error("demonstration " + std::to_string(d.id) +
                               " has x and y of other sizes than the model's");
    }
    e.count = static_cast<std::int32_t>(n);
    for (std::size_t i = 0; i < n; ++i) {
      X x{};
      Y y{};
      if (d.samples.empty()) {
        std::copy(d.xs.begin() + static_cast<std::ptrdiff_t>(i * sx),
                  d.xs.begin() + static_cast<std::ptrdiff_t>((i + 1) * sx), x.begin());
        std::copy(d.ys.begin() + static_cast<std::ptrdiff_t>(i * sy),
                  d.ys.begin() + static_cast<std::ptrdiff_t>((i + 1) * sy), y.begin());
      } else {
        std::copy(d.samples[i].state.begin(), d.samples[i].state.end(), x.begin());
        std::copy(d.samples[i].velocity.begin(), d.samples[i].velocity.end(), y.begin());
      }
      if (const char* why = implausible_reason(x, y)) {
        if (implausible_.fetch_add(1, std::memory_order_relaxed) < 5) {
          warnings_.push_back("demonstration " + std::to_string(d.id) + " sample " + std::to_string(i) +
                              " left out: " + why);
        }
        continue;
      }
      e.samples.emplace(static_cast<std::int32_t>(i), std::make_pair(x, y));
    }
    if (e.samples.empty()) demos_map_.erase(d.id);
  }
  demos.clear();
  auto model = std::make_unique<Model>(options_);  // throws std::invalid_argument
  for (const auto& [id, e] : demos_map_) {
    for (const auto& [index, xy] : e.samples) {
      const Status s = model->insert(xy.first.data(), xy.second.data(), id);
      if (s != Status::kOk) {
        throw std::runtime_error("demonstration " + std::to_string(id) + " sample " + std::to_string(index) +
                                 " refused by the model: " + to_string(s));
      }
      inserted_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  writer_ = model.get();
  control_ = model.get();
  models_.push_back(std::move(model));
  update_gauges();
}

Learner::~Learner() { stop(); }

const char* Learner::implausible_reason(const X& x, const Y& y) const {
  for (int i = 0; i < options_.state_dim; ++i) {
    const double v = x[static_cast<std::size_t>(i)];
    if (std::isfinite(v) && !bounds_.position(v)) return "a position beyond +-1000 m (store::Plausibility)";
  }
  // Non-finite values are not judged here: the model refuses them (a corrupt store is an error).
  // Two components by std::hypot of two, as always for the arm; three by std::hypot of three.
  const double speed = options_.output_dim == 3 ? std::hypot(y[0], y[1], y[2]) : std::hypot(y[0], y[1]);
  if (std::isfinite(speed) && speed > max_sample_speed_) return "a speed beyond the sample speed bound";
  return nullptr;
}

void Learner::start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_requested_ = false;
  }
  thread_ = std::thread([this] { run(); });
}

void Learner::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_requested_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

bool Learner::submit_sample(const demo_sample_t& sample) {
  Item item;
  item.demo_id = sample.demo_id;
  item.index = sample.index;
  item.count = sample.count;
  for (int i = 0; i < 8; ++i) item.x[static_cast<std::size_t>(i)] = sample.state[i];
  for (int i = 0; i < 2; ++i) item.y[static_cast<std::size_t>(i)] = sample.velocity[i];
  return submit(item);
}

bool Learner::submit_xy(std::int64_t demo_id, std::int32_t index, std::int32_t count, const double* x,
                        const double* y) {
  Item item;
  item.demo_id = demo_id;
  item.index = index;
  item.count = count;
  std::copy(x, x + options_.state_dim, item.x.begin());
  std::copy(y, y + options_.output_dim, item.y.begin());
  return submit(item);
}

bool Learner::submit(const Item& item) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (queue_.size() >= max_pending_) {
      queue_full_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    queue_.push_back(item);
    ++submitted_;
  }
  cv_.notify_one();
  return true;
}

bool Learner::submit_delete(std::int64_t demo_id) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    // Deletions get room beyond the samples' bound (they only ever shrink the data), but a flood
    // of them cannot grow the queue without bound either.
    if (queue_.size() >= 2 * max_pending_) {
      queue_full_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    Item item;
    item.is_delete = true;
    item.demo_id = demo_id;
    queue_.push_back(item);
    ++submitted_;
  }
  cv_.notify_one();
  return true;
}

bool Learner::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return cv_.wait_for(lock, timeout, [this] { return processed_ == submitted_; });
}

Model* Learner::control_model() {
  swapped_ = false;
  if (retired_.load(std::memory_order_acquire) == nullptr) {
    Model* fresh = pending_.exchange(nullptr, std::memory_order_acq_rel);
    if (fresh != nullptr) {
      retired_.store(control_, std::memory_order_release);
      control_ = fresh;
      swapped_ = true;
      swaps_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  return control_;
}

LearnerCounts Learner::counts() const {
  LearnerCounts c;
  c.inserted = inserted_.load(std::memory_order_relaxed);
  c.duplicates = duplicates_.load(std::memory_order_relaxed);
  c.count_mismatch = count_mismatch_.load(std::memory_order_relaxed);
  c.late = late_.load(std::memory_order_relaxed);
  c.model_refused = model_refused_.load(std::memory_order_relaxed);
  c.queue_full = queue_full_.load(std::memory_order_relaxed);
  c.deletions = deletions_.load(std::memory_order_relaxed);
  c.unknown_deletions = unknown_deletions_.load(std::memory_order_relaxed);
  c.rebuilds = rebuilds_.load(std::memory_order_relaxed);
  c.swaps = swaps_.load(std::memory_order_relaxed);
  c.errors = errors_.load(std::memory_order_relaxed);
  c.implausible = implausible_.load(std::memory_order_relaxed);
  return c;
}

void Learner::run() {
  std::vector<Item> batch;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      // Wake at least every 10 ms to free a retired model.
      cv_.wait_for(lock, std::chrono::milliseconds(10), [this] { return stop_requested_ || !queue_.empty(); });
      if (stop_requested_) break;
      batch.swap(queue_);
    }
    free_retired();
    if (batch.empty()) continue;
    const auto n = static_cast<std::int64_t>(batch.size());
    try {
      process(batch);
    } catch (const std::exception&) {  // e.g. out of memory building a model: keep the current one
      errors_.fetch_add(1, std::memory_order_relaxed);
    }
    batch.clear();
    {
      std::lock_guard<std::mutex> lock(mu_);
      processed_ += n;
    }
    cv_.notify_all();
  }
  free_retired();
}

void Learner::process(std::vector<Item>& batch) {
  bool rebuild = false;  // a deletion in this batch: samples after it go in with the rebuild
  for (const Item& item : batch) {
    if (item.is_delete) {
      if (demos_map_.erase(item.demo_id) > 0) {
        rebuild = true;
        deletions_.fetch_add(1, std::memory_order_relaxed);
      } else {
        unknown_deletions_.fetch_add(1, std::memory_order_relaxed);
      }
      if (deleted_.insert(item.demo_id).second) {
        deleted_order_.push_back(item.demo_id);
        if (deleted_order_.size() > kMaxDeletedRemembered) {
          deleted_.erase(deleted_order_.front());
          deleted_order_.pop_front();
        }
      }
      continue;
    }
    const Item& s = item;
    if (deleted_.count(s.demo_id) > 0) {
      late_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    auto it = demos_map_.find(s.demo_id);
    if (it != demos_map_.end()) {
      if (it->second.count != s.count) {
        count_mismatch_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (it->second.samples.count(s.index) > 0) {
        duplicates_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
    }
    const X& x = s.x;
    const Y& y = s.y;
    if (implausible_reason(x, y) != nullptr) {  // the I/O thread checks too; this keeps the model's own guarantee
      implausible_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (!rebuild) {
      const Status st = writer_->insert(x.data(), y.data(), s.demo_id);
      if (st != Status::kOk) {
        model_refused_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
    }
    inserted_.fetch_add(1, std::memory_order_relaxed);  // with a rebuild: inserted by build_model()
    DemoEntry& e = it != demos_map_.end() ? it->second : demos_map_[s.demo_id];
    e.count = s.count;
    e.samples.emplace(s.index, std::make_pair(x, y));
  }
  if (rebuild) {
    publish(build_model());
    rebuilds_.fetch_add(1, std::memory_order_relaxed);
  }
  update_gauges();
}

std::unique_ptr<Model> Learner::build_model() {
  auto model = std::make_unique<Model>(options_);
  for (auto demo = demos_map_.begin(); demo != demos_map_.end();) {
    auto& samples = demo->second.samples;
    for (auto s = samples.begin(); s != samples.end();) {
      if (model->insert(s->second.first.data(), s->second.second.data(), demo->first) == Status::kOk) {
        ++s;
      } else {
        model_refused_.fetch_add(1, std::memory_order_relaxed);
        s = samples.erase(s);  // keep the map equal to what the model holds
      }
    }
    demo = samples.empty() ? demos_map_.erase(demo) : std::next(demo);
  }
  return model;
}

void Learner::publish(std::unique_ptr<Model> fresh) {
  Model* m = fresh.get();
  models_.push_back(std::move(fresh));
  writer_ = m;
  Model* never_taken = pending_.exchange(m, std::memory_order_acq_rel);
  if (never_taken != nullptr) free_model(never_taken);  // the control thread never saw it
}

void Learner::free_retired() {
  Model* old = retired_.exchange(nullptr, std::memory_order_acq_rel);
  if (old != nullptr) free_model(old);
}

void Learner::free_model(Model* m) {
  for (auto it = models_.begin(); it != models_.end(); ++it) {
    if (it->get() == m) {
      models_.erase(it);
      return;
    }
  }
}

void Learner::update_gauges() {
  store_size_.store(static_cast<std::int64_t>(writer_->size()), std::memory_order_relaxed);
  std::int64_t n = 0;
  for (const auto& d : demos_map_) n += d.second.samples.empty() ? 0 : 1;
  demos_.store(n, std::memory_order_relaxed);
}

}  // namespace ilogmr::controller
