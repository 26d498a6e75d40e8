#include "controller/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "ilogmr/controller_mode_t.hpp"
#include "protocol/arm_features.hpp"

namespace ilogmr::controller {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("ControllerConfig::" + what); }

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

const char* mode_name(std::int32_t mode) {
  switch (mode) {
    case controller_mode_t::IDLE: return "idle";
    case controller_mode_t::TEACH: return "teach";
    case controller_mode_t::REPRODUCE: return "reproduce";
    default: return "invalid";
  }
}

void ControllerConfig::validate() const {
  if (url.empty()) fail("url must not be empty");
  if (!(rate_hz >= 1.0 && rate_hz <= 1000.0)) fail("rate_hz must be in [1, 1000] (got " + num(rate_hz) + ")");
  if (!(watchdog_ms >= 0.0 && watchdog_ms <= 60000.0)) {
    fail("watchdog_ms must be in [0, 60000] (got " + num(watchdog_ms) + ")");
  }
  if (initial_mode != controller_mode_t::IDLE && initial_mode != controller_mode_t::TEACH &&
      initial_mode != controller_mode_t::REPRODUCE) {
    fail("initial_mode must be idle, teach or reproduce (got " + std::to_string(initial_mode) + ")");
  }
  if (components < 1 || components > kMaxComponents) {
    fail("components must be in [1, " + std::to_string(kMaxComponents) + "] (got " + std::to_string(components) + ")");
  }
  if (neighbors < components) {
    fail("neighbors must be >= components (got " + std::to_string(neighbors) + " < " + std::to_string(components) + ")");
  }
  if (capacity < neighbors || capacity > (std::int64_t{1} << 26)) {
    fail("capacity must be in [neighbors, 2^26] (got " + std::to_string(capacity) + ")");
  }
  if (!(weight_power > 0.0) || !std::isfinite(weight_power)) {
    fail("weight_power must be finite and > 0 (got " + num(weight_power) + ")");
  }
  if (error_memory < 0) fail("error_memory must be >= 0 (got " + std::to_string(error_memory) + ")");
  if (!(density_power >= 0.0) || !std::isfinite(density_power)) {
    fail("density_power must be finite and >= 0 (got " + num(density_power) + ")");
  }
  if (!(covariance_regularization >= 0.0) || !std::isfinite(covariance_regularization)) {
    fail("covariance_regularization must be finite and >= 0 (got " + num(covariance_regularization) + ")");
  }
  if (!(limits.max_speed > 0.0) || !std::isfinite(limits.max_speed)) {
    fail("limits.max_speed must be > 0 and finite (got " + num(limits.max_speed) + ")");
  }
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(limits.workspace_min[i]) || !std::isfinite(limits.workspace_max[i]) ||
        !(limits.workspace_min[i] < limits.workspace_max[i])) {
      fail("limits.workspace_min must be < workspace_max on both axes (axis " + std::to_string(i) + ": " +
           num(limits.workspace_min[i]) + " vs " + num(limits.workspace_max[i]) + ")");
    }
  }
  if (!(status_hz > 0.0 && status_hz <= 100.0)) fail("status_hz must be in (0, 100] (got " + num(status_hz) + ")");
  if (sched_fifo < 0 || sched_fifo > 99) fail("sched_fifo must be in [0, 99] (got " + std::to_string(sched_fifo) + ")");
  if (max_pending_samples < 1) fail("max_pending_samples must be >= 1");
  if (max_samples_per_demo < 1) fail("max_samples_per_demo must be >= 1");
}

std::int64_t ControllerConfig::watchdog_timeout_us() const {
  const double ms = watchdog_ms > 0.0 ? watchdog_ms : 3.0 * 1000.0 / rate_hz;
  return static_cast<std::int64_t>(std::llround(ms * 1000.0));
}

Options ControllerConfig::model_options() const {
  Options o;
  o.state_dim = arm::kStateDim;
  o.output_dim = arm::kOutputDim;
  o.num_neighbors = neighbors;
  o.num_components = components;
  o.framings = framings == FramingSet::kPaper ? arm::paper_framings() : arm::all_dims_framing();
  o.capacity = static_cast<std::size_t>(capacity);
  o.covariance_regularization = covariance_regularization;
  o.conditioning = conditioning;
  o.framing_error_memory = error_memory;
  o.framing_weight_power = weight_power;
  o.density_weighting = density;
  o.density_weight_power = density_power;
  return o;
}

Limits ControllerConfig::effective_limits() const {
  Limits l = limits;
  l.lookahead_s = period_s();
  return l;
}

ParseResult parse_command_line(int argc, const char* const* argv, ControllerConfig& config) {
  ParseResult result;
  ControllerConfig& c = config;
  CLI::App app{
      "ilogmr-controller: the ILO-GMR control daemon. Loads the stored demonstrations, subscribes to\n"
      "the arm state, and (in reproduce mode) publishes a hand-velocity command every tick; learns\n"
      "demonstration samples as they arrive. Runs until SIGINT/SIGTERM (or the end of a file:// log),\n"
      "then publishes a zero command (except in teach mode) and exits 0.\n"
      "A configuration file holds `key = value` lines named like the long flags (e.g. rate = 200,\n"
      "workspace = [-0.75, 0.15, 0.75, 1.3]); flags given on the command line override it.",
      "ilogmr-controller"};
  app.set_config("--config", "", "Configuration file (key = value, TOML syntax)");
  app.allow_config_extras(CLI::config_extras_mode::error);

  std::string mode = mode_name(c.initial_mode);
  std::string framings = c.framings == FramingSet::kPaper ? "paper" : "all";
  std::string conditioning = c.conditioning == Conditioning::kFramingDims ? "framing"
                             : c.conditioning == Conditioning::kAllDims   ? "all"
                                                                          : "own";
  std::string density = c.density == DensityWeighting::kAbsolute   ? "absolute"
                        : c.density == DensityWeighting::kRelative ? "relative"
                                                                   : "off";
  std::vector<double> workspace{c.limits.workspace_min[0], c.limits.workspace_min[1], c.limits.workspace_max[0],
                                c.limits.workspace_max[1]};

  app.add_option("--url", c.url, "LCM URL to subscribe to (and publish on unless --output-url)")
      ->capture_default_str();
  app.add_option("--output-url", c.output_url,
                 "LCM URL for the command and status (default: --url); e.g. file://out.log?mode=w on replay");
  app.add_option("--store", c.store_path, "Demonstration store (SQLite) loaded read-only at start; "
                                          "a missing file starts empty")
      ->capture_default_str();
  app.add_flag("--no-store", c.no_store, "Start with no demonstrations, without opening a store");
  app.add_option("--rate", c.rate_hz, "Control rate [Hz], 1..1000")->capture_default_str();
  app.add_flag("--lockstep", c.lockstep,
               "Tick once per new state instead of on the clock (deterministic; with ilogmr-sim --lockstep "
               "or a file:// replay). The watchdog still runs on the wall clock");
  app.add_option("--watchdog-ms", c.watchdog_ms, "Stale after this long without a fresh state [ms] (0: 3 periods)")
      ->capture_default_str();
  app.add_option("--mode", mode, "Initial mode: idle, teach (both silent) or reproduce (commands the arm)")
      ->check(CLI::IsMember({"idle", "teach", "reproduce"}))
      ->capture_default_str();
  app.add_option("--framings", framings, "paper: F1, F2, F3; all: one 8-D framing (no-framing baseline)")
      ->check(CLI::IsMember({"paper", "all"}))
      ->capture_default_str();
  app.add_option("--neighbors", c.neighbors, "N, local points per framing")->capture_default_str();
  app.add_option("--components", c.components, "M, Gaussians per local mixture")->capture_default_str();
  app.add_option("--covariance-regularization", c.covariance_regularization,
                 "Added to the local covariances' diagonals [standardized units]")
      ->capture_default_str();
  app.add_option("--conditioning", conditioning,
                 "framing: each framing's GMR conditions on its own dimensions; all: on all 8 (paper-literal); "
                 "own: on its dimensions not shared by every framing (not the object's)")
      ->check(CLI::IsMember({"framing", "all", "own"}))
      ->capture_default_str();
  app.add_option("--error-memory", c.error_memory,
                 "Framing weights from the running mean of each framing's E_f over this many ticks of the episode "
                 "(0: each tick's own E_f, the paper's)")
      ->capture_default_str();
  app.add_option("--weight-power", c.weight_power, "w_f = (1 / (0.001 + E_f))^power (1: the paper's formula)")
      ->capture_default_str();
  app.add_option("--density", density,
                 "off: weights from E_f only (the paper's); absolute: also times p(x_q | local mixture)^power; "
                 "relative: times min(1, p(x_q) / p_typ)^power (Options::density_weighting)")
      ->check(CLI::IsMember({"off", "absolute", "relative"}))
      ->capture_default_str();
  app.add_option("--density-power", c.density_power, "Exponent of the density factor (--density)")
      ->capture_default_str();
  app.add_option("--capacity", c.capacity, "Most samples the model holds (preallocated)")->capture_default_str();
  app.add_option("--max-speed", c.limits.max_speed, "Hand speed limit [m/s]")->capture_default_str();
  app.add_option("--workspace", workspace, "Workspace box the hand is kept in: xmin ymin xmax ymax [m]")
      ->expected(4)
      ->capture_default_str();
  app.add_option("--status-rate", c.status_hz, "Status message rate [Hz]")->capture_default_str();
  app.add_flag("--mlockall", c.mlockall, "Lock the process's memory (warns and goes on when not permitted)");
  app.add_option("--sched-fifo", c.sched_fifo,
                 "Run the control thread SCHED_FIFO at this priority, 1..99 (warns and goes on when not permitted)")
      ->capture_default_str();
  app.add_option("--max-pending-samples", c.max_pending_samples,
                 "Samples queued for learning before further ones are refused (counted)")
      ->capture_default_str();
  app.add_option("--max-demo-samples", c.max_samples_per_demo, "Largest demonstration accepted [samples]")
      ->capture_default_str();
  app.add_flag("--debug-allocate-in-tick", c.debug_allocate_in_tick,
               "Test aid: allocate inside every tick, to show that tick_allocations counts it");
  app.add_flag("-q,--quiet", c.quiet, "No progress lines");

  std::ostringstream out;
  std::ostringstream err;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    result.exit_code = app.exit(e, out, err);
    result.message = out.str() + err.str();
    return result;
  }
  c.config_file = app.get_config_ptr() != nullptr ? app.get_config_ptr()->as<std::string>() : std::string();
  c.initial_mode = controller_mode_t::IDLE;
  if (mode == "teach") c.initial_mode = controller_mode_t::TEACH;
  if (mode == "reproduce") c.initial_mode = controller_mode_t::REPRODUCE;
  c.framings = framings == "all" ? FramingSet::kAll : FramingSet::kPaper;
  c.conditioning = conditioning == "all"   ? Conditioning::kAllDims
                   : conditioning == "own" ? Conditioning::kFramingOwnDims
                                           : Conditioning::kFramingDims;
  c.density = density == "absolute"   ? DensityWeighting::kAbsolute
              : density == "relative" ? DensityWeighting::kRelative
                                      : DensityWeighting::kOff;
  c.limits.workspace_min = {workspace[0], workspace[1]};
  c.limits.workspace_max = {workspace[2], workspace[3]};
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    result.exit_code = 2;
    result.message = std::string("ilogmr-controller: invalid configuration: ") + e.what() + "\n";
    return result;
  }
  result.run = true;
  return result;
}

}  // namespace ilogmr::controller
