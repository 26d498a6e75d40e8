#include "controller/config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "cli/app.hpp"
#include "cli/model_flags.hpp"
#include "cli/parse_exit.hpp"
#include "ilogmr/controller_mode_t.hpp"
#include "ilogmr/task_state_t.hpp"
#include "protocol/task_space.hpp"

namespace ilogmr::controller {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("ControllerConfig::" + what); }

// The framings of a task space read by a controller of arm_state_t: its states and the store's
// samples are the arm's four vectors, so only the framings may differ from the paper's.
std::vector<std::vector<int>> arm_framings_of(const task::TaskSpace& ts, const std::string& source) {
  const task::TaskSpace arm = task::arm_task_space();
  const auto names = [](const task::TaskSpace& t) {
    std::string s;
    for (const auto& v : t.state) s += (s.empty() ? "" : ", ") + v.name;
    return s;
  };
  if (ts.dim != 2) throw std::invalid_argument(source + ": /dim: arm_state_t carries 2-D points");
  if (ts.points[static_cast<std::size_t>(ts.controlled)] != "hand")
    throw std::invalid_argument(source + ": /controlled: arm_state_t's commands move the hand");
  if (names(ts) != names(arm))
    throw std::invalid_argument(source + ": /state: must be the arm's [" + names(arm) + "] (got [" + names(ts) +
                                "]): arm_state_t and the store's samples carry that state");
  return ts.framing_dims();
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The arm's space, by what a controller of arm_state_t can feed it: 2-D, the hand commanded, the
// arm's four state vectors (its framings may differ).
bool is_arm_state(const task::TaskSpace& ts) {
  const task::TaskSpace arm = task::arm_task_space();
  if (ts.dim != 2 || ts.points[static_cast<std::size_t>(ts.controlled)] != "hand") return false;
  if (ts.state.size() != arm.state.size()) return false;
  for (std::size_t i = 0; i < ts.state.size(); ++i)
    if (ts.state[i].name != arm.state[i].name) return false;
  return true;
}

// The generic path's model: the space's dims and framings, the flags' other settings; the context
// gate only when --context-radius (or its key) is given: the arm's 0.15 m is its scene's.
void use_generic_space(ControllerConfig& c, task::TaskSpace ts, bool radius_given) {
  c.generic = true;
  c.model.state_dim = ts.state_dim();
  c.model.output_dim = ts.output_dim();
  c.model.framings = ts.framing_dims();
  if (!radius_given) c.model.context_radius = 0.0;
  c.space = std::move(ts);
}

// --workspace: 4 values (xmin ymin xmax ymax) for 2-D, 6 (xmin ymin zmin xmax ymax zmax) for 3-D;
// a 3-D space without --workspace keeps the 3-D default box (protocol/scene3d.hpp).
void set_workspace(ControllerConfig& c, const std::vector<double>& w, bool given) {
  const int dim = c.command_dim();
  if (dim == 3 && !given) return;
  if (w.size() != static_cast<std::size_t>(2 * dim)) {
    throw std::invalid_argument(
        "workspace: a " + std::to_string(dim) + "-D task space takes " + std::to_string(2 * dim) + " values (" +
        (dim == 3 ? "xmin ymin zmin xmax ymax zmax" : "xmin ymin xmax ymax") + "), got " + std::to_string(w.size()));
  }
  if (dim == 2) {
    c.limits.workspace_min = {w[0], w[1]};
    c.limits.workspace_max = {w[2], w[3]};
  } else {
    c.limits.workspace3_min = {w[0], w[1], w[2]};
    c.limits.workspace3_max = {w[3], w[4], w[5]};
  }
}

}  // namespace

const char* mode_name(std::int32_t mode) {
  switch (mode) {
    case controller_mode_t::IDLE: return "idle";
    case controller_mode_t::TEACH: return "teach";
    case controller_mode_t::REPRODUCE: return "reproduce";
    case controller_mode_t::LOADING: return "loading";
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
  model.validate();
  if (model.capacity > (std::size_t{1} << 26)) {
    fail("model.capacity must be <= 2^26 (got " + std::to_string(model.capacity) + ")");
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
  if (generic) validate_generic();
  if (!(status_hz > 0.0 && status_hz <= 100.0)) fail("status_hz must be in (0, 100] (got " + num(status_hz) + ")");
  if (sched_fifo < 0 || sched_fifo > 99) fail("sched_fifo must be in [0, 99] (got " + std::to_string(sched_fifo) + ")");
  if (max_pending_samples < 1) fail("max_pending_samples must be >= 1");
  if (max_samples_per_demo < 1) fail("max_samples_per_demo must be >= 1");
  if (!(max_sample_speed_factor > 0.0) || !std::isfinite(max_sample_speed_factor)) {
    fail("max_sample_speed_factor must be > 0 and finite (got " + num(max_sample_speed_factor) + ")");
  }
  if (!(max_learn_rate >= 0.0) || !std::isfinite(max_learn_rate)) {
    fail("max_learn_rate must be >= 0 and finite (got " + num(max_learn_rate) + ")");
  }
  if (!(teach_timeout_s >= 0.0 && teach_timeout_s <= 1e6)) {
    fail("teach_timeout_s must be in [0, 1e6] (got " + num(teach_timeout_s) + ")");
  }
}

void ControllerConfig::validate_generic() const {
  const int points = static_cast<int>(space.points.size());
  if (space.dim != 2 && space.dim != 3) fail("space.dim must be 2 or 3 (got " + std::to_string(space.dim) + ")");
  if (points < 1 || points > task_state_t::MAX_POINTS) {
    fail("space.points: task_state_t carries 1.." + std::to_string(task_state_t::MAX_POINTS) + " points (got " +
         std::to_string(points) + ")");
  }
  if (space.controlled < 0 || space.controlled >= points) fail("space.controlled must name one of the points");
  if (model.state_dim != space.state_dim() || model.output_dim != space.output_dim()) {
    fail("model.state_dim and output_dim must be the space's (" + std::to_string(space.state_dim()) + ", " +
         std::to_string(space.output_dim()) + ")");
  }
  if (space.dim == 3) {
    for (std::size_t i = 0; i < 3; ++i) {
      if (!std::isfinite(limits.workspace3_min[i]) || !std::isfinite(limits.workspace3_max[i]) ||
          !(limits.workspace3_min[i] < limits.workspace3_max[i])) {
        fail("limits.workspace3_min must be < workspace3_max on every axis (axis " + std::to_string(i) + ": " +
             num(limits.workspace3_min[i]) + " vs " + num(limits.workspace3_max[i]) + ")");
      }
    }
  }
}

std::int64_t ControllerConfig::watchdog_timeout_us() const {
  const double ms = watchdog_ms > 0.0 ? watchdog_ms : 3.0 * 1000.0 / rate_hz;
  return static_cast<std::int64_t>(std::llround(ms * 1000.0));
}

Limits ControllerConfig::effective_limits() const {
  Limits l = limits;
  l.lookahead_s = period_s();
  return l;
}

std::string url_leaves_host_warning(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return "";
  const std::size_t q = url.find('?');
  if (q == std::string::npos) return "";
  std::size_t at = q + 1;
  while (at < url.size()) {  // options: key=value separated by '&'
    std::size_t end = url.find('&', at);
    if (end == std::string::npos) end = url.size();
    const std::string opt = url.substr(at, end - at);
    at = end + 1;
    if (opt.rfind("ttl=", 0) != 0) continue;
    const std::string ttl = opt.substr(4);
    if (ttl.empty() || ttl.find_first_not_of('0') == std::string::npos) return "";
    return "LCM URL " + url + " has ttl=" + ttl +
           ": its packets leave this host, and LCM has no authentication (any host on the network can "
           "command the arm or add demonstrations; use ttl=0 unless the network is trusted)";
  }
  return "";
}

ParseResult parse_command_line(int argc, const char* const* argv, ControllerConfig& config) {
  ParseResult result;
  ControllerConfig& c = config;
  CLI::App app{
      "ilogmr-controller: the ILO-GMR control daemon. Loads the stored demonstrations, subscribes to\n"
      "the arm state, and (in reproduce mode) publishes a hand-velocity command every tick; learns\n"
      "demonstration samples as they arrive. Runs until SIGINT/SIGTERM (or the end of a file:// log),\n"
      "then publishes a zero command (except in teach mode) and exits 0; every other terminating signal\n"
      "that can be caught (SIGHUP, SIGQUIT, SIGPIPE sent by another process, ...) does the same.\n"
      "Exit codes: 0 stopped, 2 usage error (bad flag, value or configuration file), 3 the store cannot\n"
      "be used (missing, damaged, more samples than --capacity), 4 an LCM URL cannot be opened.\n"
      "A configuration file holds `key = value` lines named like the long flags (e.g. rate = 200,\n"
      "workspace = [-0.75, 0.15, 0.75, 1.3]); flags given on the command line override it.",
      "ilogmr-controller"};
  app.set_config("--config", "", "Configuration file (key = value, TOML syntax)");
  cli::add_version_flag(app, "ilogmr-controller");
  app.allow_config_extras(CLI::config_extras_mode::error);

  std::string mode = mode_name(c.initial_mode);
  std::vector<double> workspace{c.limits.workspace_min[0], c.limits.workspace_min[1], c.limits.workspace_max[0],
                                c.limits.workspace_max[1]};

  app.add_option("--url", c.url, "LCM URL to subscribe to (and publish on unless --output-url)")->capture_default_str();
  app.add_option("--output-url", c.output_url,
                 "LCM URL for the command and status (default: --url); e.g. file://out.log?mode=w on replay");
  app.add_option("--store", c.store_path,
                 "Demonstration store (SQLite) loaded read-only at start (also from a read-only "
                 "filesystem); a missing file is an error unless --allow-empty-store")
      ->capture_default_str();
  app.add_flag("--allow-empty-store", c.allow_empty_store,
               "A missing --store file starts with no demonstrations (e.g. before the recorder created it)");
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
  auto* framings_flag = cli::add_arm_framings_flag(app, c.model);
  app.add_option("--task-space", c.task_space_path,
                 "Task space file (JSON: points, state vectors, framings; see src/protocol/task_spaces/). A space "
                 "whose state is the arm's four 2-D vectors keeps arm_state_t (its framings are free); any other "
                 "space takes task_state_t on ILOGMR_TASK_STATE and publishes task_command_t on ILOGMR_TASK_COMMAND")
      ->check(CLI::ExistingFile)
      ->excludes(framings_flag);
  bool task_state = false;
  app.add_flag("--task-state", task_state,
               "With --task-space: use task_state_t / task_command_t even for a space of the arm's state");
  cli::add_model_flags(app, c.model);
  app.add_option("--capacity", c.model.capacity, "Most samples the model holds (stored in chunks as they arrive)")
      ->capture_default_str();
  app.add_option("--max-speed", c.limits.max_speed, "Hand speed limit [m/s]")->capture_default_str();
  auto* workspace_flag =
      app.add_option("--workspace", workspace,
                     "Workspace box the commanded point is kept in [m]: xmin ymin xmax ymax (2-D), or xmin ymin zmin "
                     "xmax ymax zmax for a 3-D task space (default there: -1 -1 0 1 1 1.5)")
          ->expected(4, 6)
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
  app.add_option("--max-sample-speed-factor", c.max_sample_speed_factor,
                 "Refuse learned samples faster than this multiple of --max-speed (no hand moves so fast)")
      ->capture_default_str();
  app.add_option("--max-learn-rate", c.max_learn_rate,
                 "Most samples learned per second, 2 s of them in a burst; beyond: refused, counted (0: no bound)")
      ->capture_default_str();
  app.add_option("--teach-timeout-s", c.teach_timeout_s,
                 "A demonstration (BEGIN) whose END has not come after this long is cancelled: TEACH ends [s] "
                 "(0: never)")
      ->capture_default_str();
  app.add_flag("--debug-allocate-in-tick", c.debug_allocate_in_tick,
               "Test aid: allocate inside every tick, to show that tick_allocations counts it");
  app.add_flag("-q,--quiet", c.quiet, "No progress lines");

  std::ostringstream out;
  std::ostringstream err;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    result.exit_code = cli::parse_error_exit_code(app, e, out, err);
    result.message = out.str() + err.str();
    return result;
  }
  c.config_file = app.get_config_ptr() != nullptr ? app.get_config_ptr()->as<std::string>() : std::string();
  c.initial_mode = controller_mode_t::IDLE;
  if (mode == "teach") c.initial_mode = controller_mode_t::TEACH;
  if (mode == "reproduce") c.initial_mode = controller_mode_t::REPRODUCE;
  if (task_state && c.task_space_path.empty()) {
    result.exit_code = cli::kExitUsage;
    result.message = "ilogmr-controller: --task-state needs --task-space FILE\n";
    return result;
  }
  if (!c.task_space_path.empty()) {
    try {
      task::TaskSpace ts = task::load_task_space(c.task_space_path);
      if (is_arm_state(ts) && !task_state) {
        c.model.framings = arm_framings_of(ts, c.task_space_path);
      } else {
        use_generic_space(c, std::move(ts), app.get_option("--context-radius")->count() > 0);
      }
      c.model.validate();
    } catch (const std::invalid_argument& e) {
      result.exit_code = cli::kExitUsage;
      result.message = std::string("ilogmr-controller: invalid task space: ") + e.what() + "\n";
      return result;
    }
  }
  try {
    set_workspace(c, workspace, workspace_flag->count() > 0);
    c.validate();
  } catch (const std::invalid_argument& e) {
    result.exit_code = cli::kExitUsage;
    result.message = std::string("ilogmr-controller: invalid configuration: ") + e.what() + "\n";
    return result;
  }
  result.run = true;
  return result;
}

}  // namespace ilogmr::controller
