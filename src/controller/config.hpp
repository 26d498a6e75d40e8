// Configuration of the controller daemon: one struct with defaults, filled from an optional
// configuration file (key = value lines, TOML syntax, keys named like the long flags) and the
// command line (flags override the file), validated once at start-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "controller/limits.hpp"
#include "ilogmr/options.hpp"
#include "protocol/arm_features.hpp"
#include "protocol/channels.hpp"
#include "protocol/task_space.hpp"

namespace ilogmr::controller {

struct ControllerConfig {
  std::string url = channels::kDefaultUrl;  //!< LCM URL subscribed to (and published on, unless output_url)
  std::string output_url;                   //!< LCM URL the command and status go to (empty: url)
  std::string store_path = "ilogmr.db";     //!< demonstration store loaded at start (read-only)
  bool no_store = false;                    //!< start empty without opening any store
  bool allow_empty_store = false;           //!< a missing store file starts empty (else exit 3)
  double rate_hz = 100.0;                   //!< [Hz] control rate (1..1000); also sets the limits' lookahead
  bool lockstep = false;                    //!< tick once per new state instead of on the clock
  double watchdog_ms = 0.0;                 //!< [ms] stale after this without a fresh state (0: 3 periods)
  std::int32_t initial_mode = 0;            //!< controller_mode_t constant at start (IDLE)
  //! The model: the arm's (arm::model_options()); flags and configuration keys from
  //! cli::add_model_flags, cli::add_arm_framings_flag and --capacity.
  Options model = arm::model_options();
  Limits limits;                                //!< speed and workspace limits
  double status_hz = 10.0;                      //!< [Hz] status message rate
  bool mlockall = false;                        //!< try mlockall(MCL_CURRENT | MCL_FUTURE)
  int sched_fifo = 0;                           //!< SCHED_FIFO priority of the control thread (0: off)
  bool debug_allocate_in_tick = false;          //!< allocate inside every tick (proves the counter fires)
  std::int64_t max_pending_samples = 1 << 16;   //!< [-] samples queued for the learner before refusing
  std::int32_t max_samples_per_demo = 1 << 17;  //!< [-] largest demo_sample_t::count accepted
  double max_sample_speed_factor = 3.0;         //!< [-] samples faster than this x limits.max_speed are refused
  double max_learn_rate = 10'000.0;             //!< [samples/s] learning rate bound (2 s of it in one burst; 0: none)
  double teach_timeout_s = 300.0;               //!< [s] a BEGIN without END gives up TEACH after this (0: never)
  bool quiet = false;                           //!< no progress lines (errors and the exit summary stay)
  std::string config_file;                      //!< the configuration file read (empty: none)
  //! Task space file (--task-space; empty: the arm's built-in space). With arm_state_t only its
  //! framings may differ from the arm's (see src/protocol/task_space.hpp).
  std::string task_space_path;
  //! True: the generic path of a declared task space (`space`): task_state_t in on
  //! channels::kTaskState, task_command_t of space.dim out on kTaskCommand, task_sample_t learned
  //! from kTaskSample. Set by parse_command_line for a --task-space whose state is not the arm's
  //! (or any space with --task-state); false: arm_state_t in, velocity_command_t out, as before.
  bool generic = false;
  task::TaskSpace space;  //!< the declared space (generic only; empty otherwise)

  //! Throws std::invalid_argument naming the field and the broken constraint (the model's by
  //! Options::validate()).
  void validate() const;
  //! The generic path's part of validate(): the space, its model dims, the 3-D box.
  void validate_generic() const;
  //! [s] control period (1 / rate_hz).
  double period_s() const { return 1.0 / rate_hz; }
  //! [us] watchdog timeout (watchdog_ms, or 3 periods).
  std::int64_t watchdog_timeout_us() const;
  //! [-] coordinates of the commanded point: space.dim (generic) or 2 (the arm).
  int command_dim() const { return generic ? space.dim : 2; }
  //! Limits with the lookahead set to one control period.
  Limits effective_limits() const;
};

//! Name of a controller_mode_t constant ("idle", "teach", "reproduce", "loading"; "invalid"
//! otherwise).
const char* mode_name(std::int32_t mode);

//! A warning for a udpm URL whose ttl is 1 or more (its packets leave the host, and LCM has no
//! authentication); empty for ttl=0 (LCM's default when no ttl is given) and other providers.
std::string url_leaves_host_warning(const std::string& url);

//! Result of parsing the command line.
struct ParseResult {
  bool run = false;     //!< true: configuration complete and valid; start the daemon
  int exit_code = 0;    //!< when !run: 0 after --help or --version, 2 (cli::kExitUsage) on any error
  std::string message;  //!< when !run: what to print (help text or the error)
};

//! Parses argv (with --config FILE) into config and validates it. Never throws.
ParseResult parse_command_line(int argc, const char* const* argv, ControllerConfig& config);

}  // namespace ilogmr::controller
