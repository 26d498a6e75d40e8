#include "controller/demo_loader.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <lcm/lcm-cpp.hpp>

#include "controller/exchange.hpp"
#include "controller/stop_signals.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/controller_status_t.hpp"
#include "ilogmr/task_command_t.hpp"
#include "ilogmr/velocity_command_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/clock.hpp"
#include "store/demo_store.hpp"

namespace ilogmr::controller {

namespace {

// Whether the store exists; a missing one is an error unless allow_missing (then `note`).
bool store_exists(const std::string& path, bool allow_missing, LoadedDemos& out) {
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (ec) throw store::StoreError(path + ": cannot check the store file: " + ec.message());
  if (exists) return true;
  if (!allow_missing) {
    throw store::StoreError(path +
                            ": no such store (file does not exist; --allow-empty-store starts with "
                            "no demonstrations, --no-store without a store)");
  }
  out.note = "no demonstration store at " + path + ": starting with no demonstrations (--allow-empty-store)";
  return false;
}

}  // namespace

LoadedDemos load_demos(const std::string& path, std::size_t capacity, bool allow_missing,
                       const task::TaskSpace& space) {
  LoadedDemos out;
  if (!store_exists(path, allow_missing, out)) return out;
  const store::DemoStore st(path, /*read_only=*/true, space);
  std::int64_t recorded = 0;
  for (const store::DemoInfo& info : st.list()) recorded += std::max<std::int64_t>(info.num_samples, 0);
  if (recorded > static_cast<std::int64_t>(capacity)) {
    throw store::StoreError(path + ": holds " + std::to_string(recorded) +
                            " samples, more than the model's capacity of " + std::to_string(capacity) +
                            " (--capacity)");
  }
  const auto sx = static_cast<std::size_t>(space.state_dim());
  std::vector<double> x(sx);
  for (auto& [info, samples] : st.load_all_points()) {
    Demo d;
    d.id = info.id;
    for (const store::PointSample& p : samples) {
      space.make_state(p.position.data(), x.data());
      d.xs.insert(d.xs.end(), x.begin(), x.end());
      d.ys.insert(d.ys.end(), p.velocity.begin(), p.velocity.begin() + space.dim);
    }
    out.samples += static_cast<std::int64_t>(samples.size());
    out.demos.push_back(std::move(d));
  }
  return out;
}

LoadedDemos load_demos(const std::string& path, std::size_t capacity, bool allow_missing) {
  LoadedDemos out;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (ec) throw store::StoreError(path + ": cannot check the store file: " + ec.message());
  if (!exists) {
    if (!allow_missing) {
      throw store::StoreError(path +
                              ": no such store (file does not exist; --allow-empty-store starts with "
                              "no demonstrations, --no-store without a store)");
    }
    out.note = "no demonstration store at " + path + ": starting with no demonstrations (--allow-empty-store)";
    return out;
  }
  const store::DemoStore st(path, /*read_only=*/true);
  // The capacity, from the demonstrations' records, before any sample is read.
  std::int64_t recorded = 0;
  const std::vector<store::DemoInfo> infos = st.list();
  for (const store::DemoInfo& info : infos) recorded += std::max<std::int64_t>(info.num_samples, 0);
  if (recorded > static_cast<std::int64_t>(capacity)) {
    throw store::StoreError(path + ": holds " + std::to_string(recorded) + " samples in " +
                            std::to_string(infos.size()) + " demonstrations, more than the model's capacity of " +
                            std::to_string(capacity) + " (--capacity)");
  }
  auto all = st.load_all();
  out.demos.reserve(all.size());
  for (auto& [info, samples] : all) {
    if (static_cast<std::int64_t>(samples.size()) != info.num_samples) {
      throw store::StoreError(path + ": demonstration " + std::to_string(info.id) + " holds " +
                              std::to_string(samples.size()) + " samples, its record says " +
                              std::to_string(info.num_samples));
    }
    out.samples += static_cast<std::int64_t>(samples.size());
    out.demos.push_back(Demo{info.id, std::move(samples), {}, {}});
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// LoadingBeacon.

struct LoadingBeacon::Bus {
  explicit Bus(const std::string& url) : lcm(url) {}
  lcm::LCM lcm;
};

namespace {

const std::string& publish_url(const ControllerConfig& c) { return c.output_url.empty() ? c.url : c.output_url; }

}  // namespace

bool LoadingBeacon::applies(const ControllerConfig& config) { return publish_url(config).rfind("udpm://", 0) == 0; }

LoadingBeacon::LoadingBeacon(const ControllerConfig& config, const sigset_t& signals)
    : config_(config), signals_(signals) {
  // Publishing only: the udpm receive socket is set up on the first subscription, which this
  // instance never makes, so the port stays free for the controller.
  auto bus = std::make_unique<Bus>(publish_url(config));
  if (!bus->lcm.good()) throw std::runtime_error("cannot open LCM URL '" + publish_url(config) + "'");
  bus_ = std::move(bus);
  thread_ = std::thread([this] { run(); });
}

LoadingBeacon::~LoadingBeacon() { stop(); }

void LoadingBeacon::stop(bool final_command) {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (final_command && bus_ != nullptr) publish_shutdown();
  bus_.reset();
}

namespace {

// A zero command with these flags on the configuration's command channel: velocity_command_t on
// the arm's, task_command_t of the space's dim on the generic path's.
int publish_zero(lcm::LCM& lcm, const ControllerConfig& c, std::int32_t flags) {
  if (c.generic) {
    task_command_t cmd{};
    cmd.dim = c.command_dim();
    cmd.state_seq = -1;
    cmd.flags = flags;
    cmd.utime = wall_utime();
    return lcm.publish(channels::kTaskCommand, &cmd);
  }
  velocity_command_t cmd{};
  cmd.state_seq = -1;
  cmd.flags = flags;
  cmd.utime = wall_utime();
  return lcm.publish(channels::kCommand, &cmd);
}

}  // namespace

void LoadingBeacon::publish_shutdown() {
  if (config_.initial_mode == controller_mode_t::TEACH) return;
  if (publish_zero(bus_->lcm, config_, velocity_command_t::FLAG_SHUTDOWN) == 0) {
    published_.fetch_add(1, std::memory_order_relaxed);
  }
}

void LoadingBeacon::run() {
  const bool commands = config_.initial_mode == controller_mode_t::REPRODUCE;
  const auto command_period = static_cast<std::int64_t>(1e9 / config_.rate_hz);
  const auto status_period = static_cast<std::int64_t>(1e9 / config_.status_hz);
  std::int64_t next_command = monotonic_ns();
  std::int64_t next_status = next_command;
  const auto publish = [this](const std::string& channel, const auto& msg) {
    if (bus_->lcm.publish(channel, &msg) == 0) published_.fetch_add(1, std::memory_order_relaxed);
  };
  controller_status_t st{};
  st.mode = controller_mode_t::LOADING;
  st.stale = 1;
  std::int64_t sent = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    const std::int64_t now = monotonic_ns();
    if (commands && now >= next_command) {
      if (publish_zero(bus_->lcm, config_, velocity_command_t::FLAG_NO_DATA) == 0) {
        published_.fetch_add(1, std::memory_order_relaxed);
      }
      ++sent;
      next_command = std::max(next_command + command_period, now);
    }
    if (now >= next_status) {
      st.utime = wall_utime();
      st.commands = sent;
      publish(channels::kStatus, st);
      next_status = std::max(next_status + status_period, now);
    }
    const std::int64_t next = commands ? std::min(next_command, next_status) : next_status;
    const std::int64_t wait_ns = std::clamp<std::int64_t>(next - monotonic_ns(), 0, 10'000'000);
    const timespec wait{0, static_cast<long>(wait_ns)};
    siginfo_t info{};
    const int sig = sigtimedwait(&signals_, &info, &wait);
    if (!stops_daemon(sig, info)) continue;
    // A stop request during the load: the final zero command, then exit (nothing to flush).
    publish_shutdown();
    st.utime = wall_utime();
    publish(channels::kStatus, st);
    std::fprintf(stderr, "ilogmr-controller: %s while loading: stopping; %s; exit\n", signal_name(sig).c_str(),
                 config_.initial_mode != controller_mode_t::TEACH ? "final zero command (FLAG_SHUTDOWN) published"
                                                                  : "teach mode: no final command");
    std::_Exit(0);
  }
}

}  // namespace ilogmr::controller
