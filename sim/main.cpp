// ilogmr-sim: the Box2D arm simulator as an LCM process (see sim_node.hpp for the protocol).
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <sstream>
#include <string>

#include "cli/app.hpp"
#include "protocol/channels.hpp"
#include "protocol/udpm_port.hpp"
#include "sim/sim_node.hpp"

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int /*sig*/) { g_stop.store(true); }

// Parses "x,y" [m]; throws CLI::ValidationError with the option's name on bad input.
ilogmr::sim::Vec2 parse_point(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  double x = 0, y = 0;
  char comma = 0;
  if (!(in >> x >> comma >> y) || comma != ',' || !(in >> std::ws).eof() || !std::isfinite(x) || !std::isfinite(y)) {
    throw CLI::ValidationError(name, "expected two finite numbers 'x,y' in metres, got '" + text + "'");
  }
  return {x, y};
}

std::string format_point(const ilogmr::sim::Vec2& p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g,%g", p[0], p[1]);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  namespace ch = ilogmr::channels;
  ilogmr::sim::SimNodeOptions opt;
  std::string url = ch::kDefaultUrl;
  std::string object_text, start_text;

  CLI::App app{
      "ilogmr-sim: Box2D planar 3-link arm (zero gravity, motor joints with limits). Publishes "
      "arm_state_t on " +
      std::string(ch::kState) + " every step; applies velocity_command_t from " + ch::kCommand +
      " (hand velocity, resolved by damped least squares) and scene_reset_t from " + ch::kReset + "."};
  app.add_option("--url", url, "LCM URL")->capture_default_str();
  app.add_option("--rate-hz", opt.rate_hz, "step rate [Hz]; physics dt = 1/rate (real time unless --lockstep)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 10000.0));
  app.add_flag("--lockstep", opt.lockstep,
               "deterministic: publish state k, wait for the command with state_seq == k (or a reset, or "
               "--lockstep-timeout-ms), then step; as fast as the peers answer");
  app.add_option("--lockstep-timeout-ms", opt.lockstep_timeout_ms,
                 "[ms] lockstep: wall time to wait for a command before stepping with zero")
      ->capture_default_str()
      ->check(CLI::Range(1, 600000));
  app.add_option("--command-timeout-ms", opt.command_timeout_ms,
                 "[ms] real time: a command older than this counts as zero (the arm holds still)")
      ->capture_default_str()
      ->check(CLI::Range(1, 600000));
  app.add_option("--max-steps", opt.max_steps,
                 "stop after this many steps, a reset counting as one (0: run until SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--object", object_text, "initial object position 'x,y' [m], robot frame")
      ->default_str(format_point(opt.object));
  app.add_option("--start", start_text, "initial hand position 'x,y' [m], robot frame")
      ->default_str(format_point(opt.start));
  app.add_option("--progress-s", opt.progress_period_s, "[s] wall time between progress lines (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", opt.quiet,
               "no start-up or progress lines (a non-default URL and the exit summary are still printed)");
  ilogmr::cli::add_version_flag(app, "ilogmr-sim");
  try {
    app.parse(argc, argv);
    if (!object_text.empty()) opt.object = parse_point(object_text, "--object");
    if (!start_text.empty()) opt.start = parse_point(start_text, "--start");
  } catch (const CLI::ParseError& e) {
    return ilogmr::cli::parse_error_exit_code(app, e, std::cout, std::cerr);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  try {
    // A non-default URL is always shown, even with --quiet: the bus the arm listens on.
    if (url != ch::kDefaultUrl) std::printf("ilogmr-sim: LCM URL %s\n", url.c_str());
    if (const std::string why = ilogmr::udpm_port_problem(url); !why.empty()) {
      std::fprintf(stderr, "ilogmr-sim: %s\n", why.c_str());
      return 2;
    }
    lcm::LCM lcm(url);
    if (!lcm.good()) {
      std::fprintf(stderr,
                   "ilogmr-sim: cannot open LCM URL '%s' (for udpm: is there a multicast route? "
                   "e.g. 'ip route add 224.0.0.0/4 dev lo')\n",
                   url.c_str());
      return 2;
    }
    ilogmr::sim::SimNode node(lcm, opt);
    if (!opt.quiet) {
      const auto h = node.arm().hand();
      std::printf("ilogmr-sim: %s at %.0f Hz (dt %.4f s), hand (%.3f, %.3f), object (%.3f, %.3f)%s\n",
                  opt.lockstep ? "lockstep" : "real time", opt.rate_hz, 1.0 / opt.rate_hz, h[0], h[1], opt.object[0],
                  opt.object[1],
                  opt.max_steps > 0 ? (", max " + std::to_string(opt.max_steps) + " steps").c_str() : "");
      std::fflush(stdout);
    }
    node.run(g_stop);
    std::printf("%s\n", node.summary().c_str());
    std::fflush(stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ilogmr-sim: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
