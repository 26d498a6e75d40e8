// ilogmr-sim3d: the 3-D kinematic hand (sim/hand3d_sim.hpp) as its own process over LCM. Publishes
// task_state_t (the points of a 3-D task space, default task_spaces/hand3d.json: hand, start, base,
// cup) on ILOGMR_TASK_STATE every step, applies task_command_t velocities from ILOGMR_TASK_COMMAND,
// and takes scene3d_reset_t on ILOGMR_TASK_RESET. Real time (--rate) or --lockstep: state k is
// published, then the step waits for the command answering k (or a reset, or the timeout: zero).
#include <lcm/lcm-cpp.hpp>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli/app.hpp"
#include "ilogmr/scene3d_reset_t.hpp"
#include "ilogmr/task_command_t.hpp"
#include "ilogmr/task_reset_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/channels.hpp"
#include "protocol/lcm_codec.hpp"
#include "protocol/scene.hpp"
#include "protocol/task_space.hpp"
#include "protocol/udpm_port.hpp"
#include "sim/hand3d_sim.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

enum class Role { kHand, kStart, kBase, kObject };

// Each point of the space is the hand (its controlled point), the start, the base (the origin) or
// an object (placed by a reset).
std::vector<Role> roles_of(const ilogmr::task::TaskSpace& ts) {
  std::vector<Role> roles;
  for (std::size_t p = 0; p < ts.points.size(); ++p) {
    const std::string& n = ts.points[p];
    if (static_cast<int>(p) == ts.controlled) {
      roles.push_back(Role::kHand);
    } else if (n == "start") {
      roles.push_back(Role::kStart);
    } else if (n == "base") {
      roles.push_back(Role::kBase);
    } else {
      roles.push_back(Role::kObject);
    }
  }
  return roles;
}

class Node {
 public:
  Node(lcm::LCM& lcm, ilogmr::sim::Hand3dSim& sim, std::vector<Role> roles, int dim)
      : lcm_(lcm), sim_(sim), roles_(std::move(roles)), dim_(dim), fixed_(roles_.size()) {
    lcm_.subscribe(ilogmr::channels::kTaskCommand, &Node::on_command, this);
    lcm_.subscribe(ilogmr::channels::kTaskReset, &Node::on_reset, this);
    lcm_.subscribe(ilogmr::channels::kTaskScene, &Node::on_scene, this);
    // The first object at the simulator's initial object; further objects at the origin until a reset.
    for (std::size_t p = 0; p < roles_.size(); ++p)
      if (roles_[p] == Role::kObject) {
        fixed_[p] = sim_.state().object;
        break;
      }
  }
  void publish_state() {
    ilogmr::task_state_t s{};
    s.utime = utime_;
    s.seq = seq_;
    s.episode_id = episode_;
    s.dim = dim_;
    s.num_points = static_cast<std::int32_t>(roles_.size());
    const auto& st = sim_.state();
    const auto d = static_cast<std::size_t>(dim_);
    for (std::size_t p = 0; p < roles_.size(); ++p) {
      const ilogmr::sim::Vec3 zero{0.0, 0.0, 0.0};
      const ilogmr::sim::Vec3& v = roles_[p] == Role::kHand    ? st.hand
                                   : roles_[p] == Role::kStart ? st.start
                                   : roles_[p] == Role::kBase  ? zero
                                                               : fixed_[p];
      for (std::size_t c = 0; c < d; ++c) s.position[p * d + c] = v[c];
      s.valid[p] = 1;
    }
    if (buf_.encode(s)) lcm_.publish(ilogmr::channels::kTaskState, buf_.data(), buf_.size());
  }
  // One step: the reset if one is pending, else the answering command (zero if none).
  void step() {
    if (reset_pending_) {
      sim_.reset(reset_.start, reset_.object);
      for (std::size_t p = 0; p < roles_.size(); ++p)
        if (roles_[p] == Role::kObject) fixed_[p] = reset_.points[p];
      reset_pending_ = false;
      ++episode_;
      ++resets_;
    } else {
      if (sim_.step(have_command_ ? command_ : ilogmr::sim::Vec3{0.0, 0.0, 0.0})) ++clamped_;
    }
    have_command_ = false;
    ++seq_;
    utime_ += static_cast<std::int64_t>(std::llround(sim_.dt() * 1e6));
    ++steps_;
  }
  bool answered() const { return have_command_ || reset_pending_; }
  void summary() const {
    std::fprintf(stderr,
                 "ilogmr-sim3d: %lld steps, %lld resets, %lld commands applied, %lld clamped steps, %lld lockstep "
                 "timeouts; rejected %lld commands\n",
                 static_cast<long long>(steps_), static_cast<long long>(resets_), static_cast<long long>(commands_),
                 static_cast<long long>(clamped_), static_cast<long long>(timeouts_),
                 static_cast<long long>(rejected_));
  }
  std::int64_t timeouts_ = 0;
  std::int64_t steps_ = 0;
  bool lockstep = false;

 private:
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    ilogmr::task_command_t c{};
    if (!ilogmr::decode_exact(rbuf->data, rbuf->data_size, c) || c.dim != dim_ || !std::isfinite(c.velocity[0]) ||
        !std::isfinite(c.velocity[1]) || !std::isfinite(c.velocity[2])) {
      ++rejected_;
      return;
    }
    // Lockstep: only the answer to the latest state; real time: any (state_seq -1 included).
    if (lockstep ? c.state_seq != seq_ : (c.state_seq > seq_)) {
      ++rejected_;
      return;
    }
    command_ = {c.velocity[0], c.velocity[1], dim_ == 3 ? c.velocity[2] : 0.0};
    have_command_ = true;
    ++commands_;
  }
  // Any space: every point's position; the controlled point's is the start.
  void on_scene(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    ilogmr::task_reset_t r{};
    const auto d = static_cast<std::size_t>(dim_);
    if (!ilogmr::decode_exact(rbuf->data, rbuf->data_size, r) || r.dim != dim_ ||
        r.num_points != static_cast<std::int32_t>(roles_.size())) {
      ++rejected_;
      return;
    }
    for (std::size_t i = 0; i < d * roles_.size(); ++i) {
      if (!std::isfinite(r.position[i])) {
        ++rejected_;
        return;
      }
    }
    reset_.points.assign(roles_.size(), ilogmr::sim::Vec3{0.0, 0.0, 0.0});
    for (std::size_t p = 0; p < roles_.size(); ++p) {
      for (std::size_t c = 0; c < d; ++c) reset_.points[p][c] = r.position[p * d + c];
      if (roles_[p] == Role::kHand) reset_.start = reset_.points[p];
    }
    reset_.object = sim_.state().object;
    reset_pending_ = true;
  }
  // The 3-D example's scene: the start and the (first) object.
  void on_reset(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    ilogmr::scene3d_reset_t r{};
    if (dim_ != 3 || !ilogmr::decode_exact(rbuf->data, rbuf->data_size, r)) {
      ++rejected_;
      return;
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(r.start[i]) || !std::isfinite(r.object[i])) {
        ++rejected_;
        return;
      }
      reset_.start[static_cast<std::size_t>(i)] = r.start[i];
      reset_.object[static_cast<std::size_t>(i)] = r.object[i];
    }
    reset_.points.assign(roles_.size(), ilogmr::sim::Vec3{0.0, 0.0, 0.0});
    for (std::size_t p = 0; p < roles_.size(); ++p)
      if (roles_[p] == Role::kObject) {
        reset_.points[p] = reset_.object;
        break;
      }
    reset_pending_ = true;
  }

  lcm::LCM& lcm_;
  ilogmr::sim::Hand3dSim& sim_;
  std::vector<Role> roles_;
  ilogmr::EncodeBuffer<512> buf_;
  std::int64_t seq_ = 0, episode_ = 0, utime_ = 1'000'000;
  ilogmr::sim::Vec3 command_{};
  bool have_command_ = false;
  int dim_;
  std::vector<ilogmr::sim::Vec3> fixed_;  // per point: the objects' positions (the others unused)
  struct {
    ilogmr::sim::Vec3 start{}, object{};
    std::vector<ilogmr::sim::Vec3> points;
  } reset_;
  bool reset_pending_ = false;
  std::int64_t resets_ = 0, commands_ = 0, clamped_ = 0, rejected_ = 0;
};

std::vector<double> parse_vec3(const std::string& s, const char* flag) {
  std::vector<double> v;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = s.find(',', at);
    v.push_back(std::stod(s.substr(at, comma == std::string::npos ? std::string::npos : comma - at)));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (v.size() != 3) throw std::invalid_argument(std::string(flag) + ": expected x,y,z");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilogmr-sim3d: a 3-D kinematic hand (a point following task_command_t velocities with a speed limit)\n"
      "publishing task_state_t (hand, start, base, object) on ILOGMR_TASK_STATE; scene3d_reset_t on\n"
      "ILOGMR_TASK_RESET moves the hand to a start and places the object; task_reset_t on ILOGMR_TASK_SCENE\n"
      "places every point of any 2-D or 3-D --task-space (e.g. two_objects.json). SIGINT/SIGTERM stop (exit 0).",
      "ilogmr-sim3d"};
  std::string url = ilogmr::channels::kDefaultUrl;
  std::string space_file = std::string(ILOGMR_TASK_SPACES_DIR) + "/hand3d.json";
  bool lockstep = false;
  int timeout_ms = 200;
  double rate = 100.0, dt = 0.01, max_speed = ilogmr::scene3d::kMaxHandSpeed;
  long long max_steps = 0;
  std::string start = "0,0,0.6", object = "0.3,0.3,0.1";
  app.add_option("--url", url, "LCM URL")->capture_default_str();
  app.add_option("--task-space", space_file,
                 "Task space whose points are published, in its order (2-D or 3-D; its controlled point is the hand, "
                 "`start` the start, `base` the origin, every other point an object placed by a reset)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_flag("--lockstep", lockstep, "Step once per answered state (or reset, or timeout), deterministic");
  app.add_option("--lockstep-timeout-ms", timeout_ms, "Wall time to wait for the answer in lockstep [ms]")
      ->capture_default_str();
  app.add_option("--rate", rate, "Steps per second in real time [Hz]")->capture_default_str();
  app.add_option("--dt", dt, "Simulated time per step [s]")->capture_default_str();
  app.add_option("--max-speed", max_speed, "Hand speed limit [m/s]")->capture_default_str();
  app.add_option("--max-steps", max_steps, "Stop after this many steps (0: run until a signal)")->capture_default_str();
  app.add_option("--start", start, "Initial hand start x,y,z [m]")->capture_default_str();
  app.add_option("--object", object, "Initial object x,y,z [m]")->capture_default_str();
  ilogmr::cli::add_version_flag(app, "ilogmr-sim3d");
  ILOGMR_CLI_PARSE(app, argc, argv);
  try {
    if (!(dt > 0.0 && dt <= 1.0) || !(rate >= 1.0 && rate <= 10000.0) || !(max_speed > 0.0) || timeout_ms < 1)
      throw std::invalid_argument(
          "--dt must be in (0, 1], --rate in [1, 10000], --max-speed > 0, --lockstep-timeout-ms >= 1");
    const ilogmr::task::TaskSpace space = ilogmr::task::load_task_space(space_file);
    const auto roles = roles_of(space);
    if (const std::string why = ilogmr::udpm_port_problem(url); !why.empty()) throw std::runtime_error(why);
    lcm::LCM lcm(url);
    if (!lcm.good()) throw std::runtime_error("cannot open LCM URL " + url);
    // A 2-D space: the arm scene's box in x, y (z stays 0).
    const bool planar = space.dim == 2;
    const ilogmr::sim::Vec3 lo =
        planar ? ilogmr::sim::Vec3{ilogmr::scene::kWorkspaceMin[0], ilogmr::scene::kWorkspaceMin[1], -1.0}
               : ilogmr::scene3d::kWorkspaceMin;
    const ilogmr::sim::Vec3 hi =
        planar ? ilogmr::sim::Vec3{ilogmr::scene::kWorkspaceMax[0], ilogmr::scene::kWorkspaceMax[1], 1.0}
               : ilogmr::scene3d::kWorkspaceMax;
    ilogmr::sim::Hand3dSim sim(dt, max_speed, lo, hi);
    auto s = parse_vec3(start, "--start"), o = parse_vec3(object, "--object");
    if (planar) s[2] = o[2] = 0.0;
    sim.reset({s[0], s[1], s[2]}, {o[0], o[1], o[2]});
    Node node(lcm, sim, roles, space.dim);
    node.lockstep = lockstep;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    using Clock = std::chrono::steady_clock;
    auto next = Clock::now();
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
    while (!g_stop && (max_steps <= 0 || node.steps_ < max_steps)) {
      node.publish_state();
      const auto deadline = lockstep ? Clock::now() + std::chrono::milliseconds(timeout_ms) : (next += period);
      while (!g_stop && Clock::now() < deadline && !(lockstep && node.answered())) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        lcm.handleTimeout(static_cast<int>(std::max<long long>(1, std::min<long long>(left, 50))));
      }
      if (lockstep && !node.answered()) ++node.timeouts_;
      node.step();
    }
    node.summary();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ilogmr-sim3d: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
