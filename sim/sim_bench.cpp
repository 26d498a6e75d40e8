// ilogmr-sim-bench: speed of the simulator. Prints p50/p99/max of
//  1. ArmSim::step compute time (DLS + Box2D step) [us];
//  2. lockstep over memq:// (node and responder on one LCM instance, one thread) [steps/s, us/step];
//  3. lockstep over a udpm URL (node and responder on two LCM instances and threads), if it opens.
// With --respond URL it is instead a peer process for ilogmr-sim --lockstep: it answers every state
// with a command stamped with the state's seq, until --steps states or SIGINT/SIGTERM.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>
#include <vector>

#include "cli/app.hpp"
#include "protocol/channels.hpp"
#include "sim/sim_node.hpp"

namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int /*sig*/) { g_stop.store(true); }
namespace ch = ilogmr::channels;
namespace sim = ilogmr::sim;

void print_stats(const char* what, std::vector<double>& us) {
  if (us.empty()) {
    std::printf("%-34s no samples\n", what);
    return;
  }
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[static_cast<size_t>(p * static_cast<double>(us.size() - 1))]; };
  std::printf("%-34s n=%zu p50=%.1f us p99=%.1f us max=%.1f us\n", what, us.size(), q(0.5), q(0.99), us.back());
}

// A circle of radius 0.1 m around the centre: the commanded hand velocity at step k.
sim::Vec2 circle_velocity(std::int64_t k, double dt) {
  const double w = 2 * sim::kPi / 4.0;  // one turn in 4 s
  const double t = static_cast<double>(k) * dt;
  return {-0.1 * w * std::sin(w * t), 0.1 * w * std::cos(w * t)};
}

// Answers every state with a command stamped with its seq; records the state arrival times.
struct Responder {
  lcm::LCM* out = nullptr;
  double dt = 0.01;
  std::vector<Clock::time_point> arrivals;
  ilogmr::arm_state_t state{};
  ilogmr::velocity_command_t cmd{};
  ilogmr::EncodeBuffer<256> buf;
  std::int64_t answered = 0;
  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    if (arrivals.size() < arrivals.capacity()) arrivals.push_back(Clock::now());
    if (!ilogmr::decode_exact(rbuf->data, rbuf->data_size, state)) return;
    const sim::Vec2 v = circle_velocity(state.seq, dt);
    cmd.utime = state.utime;
    cmd.state_seq = state.seq;
    cmd.velocity[0] = v[0];
    cmd.velocity[1] = v[1];
    cmd.flags = ilogmr::velocity_command_t::FLAG_VALID;
    if (buf.encode(cmd)) out->publish(ch::kCommand, buf.data(), buf.size());
    ++answered;
  }
};

void report_lockstep(const char* what, const sim::SimNodeCounters& c, Responder& r) {
  const double n = static_cast<double>(c.steps + c.resets);
  std::printf("%s: %lld steps in %.3f s = %.0f steps/s (lockstep timeouts %lld, rejected %lld)\n", what,
              static_cast<long long>(c.steps + c.resets), c.wall_s, n / c.wall_s,
              static_cast<long long>(c.lockstep_timeouts), static_cast<long long>(c.rejected()));
  std::vector<double> us;
  for (size_t i = 1; i < r.arrivals.size(); ++i) {
    us.push_back(std::chrono::duration<double, std::micro>(r.arrivals[i] - r.arrivals[i - 1]).count());
  }
  print_stats("  state-to-state period", us);
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t steps = 20000;
  // A port of its own, so the benchmark never mixes with a system running on the default URL.
  std::string udpm = "udpm://239.255.76.67:7691?ttl=0";
  std::string respond_url;
  CLI::App app{"ilogmr-sim-bench: ArmSim step cost and lockstep throughput of the simulator node"};
  app.add_option("--steps", steps, "steps per measurement (--respond: states to answer)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--udpm-url", udpm, "URL for the two-instance lockstep run ('' to skip)")->capture_default_str();
  app.add_option("--respond", respond_url,
                 "be the peer of an ilogmr-sim --lockstep process on this URL instead of benchmarking");
  ilogmr::cli::add_version_flag(app, "ilogmr-sim-bench");
  ILOGMR_CLI_PARSE(app, argc, argv);

  if (!respond_url.empty()) {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    lcm::LCM lcm(respond_url);
    if (!lcm.good()) {
      std::fprintf(stderr, "ilogmr-sim-bench: cannot open LCM URL '%s'\n", respond_url.c_str());
      return 2;
    }
    Responder r;
    r.out = &lcm;
    r.arrivals.reserve(static_cast<size_t>(steps) + 1);
    lcm.subscribe(ch::kState, &Responder::on_state, &r);
    const auto t0 = Clock::now();
    while (!g_stop.load() && r.answered < steps) lcm.handleTimeout(20);
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("ilogmr-sim-bench: answered %lld states in %.3f s\n", static_cast<long long>(r.answered), wall);
    std::vector<double> us;
    for (size_t i = 1; i < r.arrivals.size(); ++i) {
      us.push_back(std::chrono::duration<double, std::micro>(r.arrivals[i] - r.arrivals[i - 1]).count());
    }
    print_stats("  state-to-state period", us);
    return 0;
  }

  // 1. Step compute time.
  {
    sim::ArmSim arm;
    std::vector<double> us;
    us.reserve(static_cast<size_t>(steps));
    for (std::int64_t k = 0; k < steps; ++k) {
      const auto v = circle_velocity(k, arm.options().dt);
      const auto t0 = Clock::now();
      arm.step(v);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    print_stats("ArmSim::step compute", us);
    std::printf("  hand after %lld steps: (%.4f, %.4f)\n", static_cast<long long>(steps), arm.hand()[0], arm.hand()[1]);
  }

  sim::SimNodeOptions opt;
  opt.lockstep = true;
  opt.max_steps = steps;
  opt.quiet = true;

  // 2. memq: one instance, the responder runs inside the node's handle().
  {
    lcm::LCM lcm("memq://");
    Responder r;
    r.out = &lcm;
    r.dt = 1.0 / opt.rate_hz;
    r.arrivals.reserve(static_cast<size_t>(steps) + 1);
    lcm.subscribe(ch::kState, &Responder::on_state, &r);
    sim::SimNode node(lcm, opt);
    std::atomic<bool> stop{false};
    const auto c = node.run(stop);
    report_lockstep("lockstep memq://", c, r);
  }

  // 3. udpm: two instances, responder in its own thread.
  if (!udpm.empty()) {
    lcm::LCM a(udpm), b(udpm);
    if (!a.good() || !b.good()) {
      std::printf("lockstep %s: cannot open (no multicast route?), skipped\n", udpm.c_str());
      return 0;
    }
    Responder r;
    r.out = &b;
    r.dt = 1.0 / opt.rate_hz;
    r.arrivals.reserve(static_cast<size_t>(steps) + 1);
    b.subscribe(ch::kState, &Responder::on_state, &r);
    std::atomic<bool> stop{false}, responder_stop{false};
    std::thread responder([&] {
      while (!responder_stop.load()) b.handleTimeout(20);
    });
    sim::SimNode node(a, opt);
    const auto c = node.run(stop);
    responder_stop.store(true);
    responder.join();
    report_lockstep(("lockstep " + udpm).c_str(), c, r);
  }
  return 0;
}
