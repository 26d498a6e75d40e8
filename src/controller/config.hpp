// Configuration of the controller daemon: one struct with defaults, filled from an optional
// configuration file (key = value lines, TOML syntax, keys named like the long flags) and the
// command line (flags override the file), validated once at start-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "controller/limits.hpp"
#include "ilogmr/options.hpp"
#include "protocol/channels.hpp"

namespace ilogmr::controller {

//! Which framings the model uses.
enum class FramingSet : int {
  kPaper = 0,  //!< F1, F2, F3 of the paper (protocol/arm_features.hpp)
  kAll = 1,    //!< one framing over all 8 dimensions (the fig. 11 baseline)
};

struct ControllerConfig {
  std::string url = channels::kDefaultUrl;  //!< LCM URL subscribed to (and published on, unless output_url)
  std::string output_url;                   //!< LCM URL the command and status go to (empty: url)
  std::string store_path = "ilogmr.db";      //!< demonstration store loaded at start (read-only)
  bool no_store = false;                    //!< start empty without opening any store
  double rate_hz = 100.0;                   //!< [Hz] control rate (1..1000); also sets the limits' lookahead
  bool lockstep = false;                    //!< tick once per new state instead of on the clock
  double watchdog_ms = 0.0;                 //!< [ms] stale after this without a fresh state (0: 3 periods)
  std::int32_t initial_mode = 0;            //!< controller_mode_t constant at start (IDLE)
  FramingSet framings = FramingSet::kPaper; //!< framing set of the model
  int neighbors = Options{}.num_neighbors;  //!< [-] N, local points per framing
  int components = 2;                       //!< [-] M, Gaussians per local mixture
  //! [-] Options::covariance_regularization (standardized units; ridge of the local regressions)
  double covariance_regularization = Options{}.covariance_regularization;
  Conditioning conditioning = Options{}.conditioning;  //!< what each framing's GMR conditions on
  //! [-] Options::framing_error_memory: weights from the mean E_f over this many ticks (0: the paper's)
  int error_memory = Options{}.framing_error_memory;
  //! [-] Options::framing_weight_power: w_f = (1 / (0.001 + E_f))^power (1: the paper's)
  double weight_power = Options{}.framing_weight_power;
  //! Options::density_weighting: the framing weights also times the local mixture's density at
  //! the query (off: the paper's), and its exponent Options::density_weight_power.
  DensityWeighting density = Options{}.density_weighting;
  double density_power = Options{}.density_weight_power;
  std::int64_t capacity = 1 << 18;          //!< [-] most samples the model holds (preallocated)
  Limits limits;                            //!< speed and workspace limits
  double status_hz = 10.0;                  //!< [Hz] status message rate
  bool mlockall = false;                    //!< try mlockall(MCL_CURRENT | MCL_FUTURE)
  int sched_fifo = 0;                       //!< SCHED_FIFO priority of the control thread (0: off)
  bool debug_allocate_in_tick = false;      //!< allocate inside every tick (proves the counter fires)
  std::int64_t max_pending_samples = 1 << 16;  //!< [-] samples queued for the learner before refusing
  std::int32_t max_samples_per_demo = 1 << 17; //!< [-] largest demo_sample_t::count accepted
  bool quiet = false;                       //!< no progress lines (errors and the exit summary stay)
  std::string config_file;                  //!< the configuration file read (empty: none)

  //! Throws std::invalid_argument naming the field and the broken constraint.
  void validate() const;
  //! [s] control period (1 / rate_hz).
  double period_s() const { return 1.0 / rate_hz; }
  //! [us] watchdog timeout (watchdog_ms, or 3 periods).
  std::int64_t watchdog_timeout_us() const;
  //! Model options: paper state (8-D) and output (2-D), N, M, the framings, capacity.
  Options model_options() const;
  //! Limits with the lookahead set to one control period.
  Limits effective_limits() const;
};

//! Name of a controller_mode_t constant ("idle", "teach", "reproduce"; "invalid" otherwise).
const char* mode_name(std::int32_t mode);

//! Result of parsing the command line.
struct ParseResult {
  bool run = false;     //!< true: configuration complete and valid; start the daemon
  int exit_code = 0;    //!< when !run: the process exit code (0 after --help)
  std::string message;  //!< when !run: what to print (help text or the error)
};

//! Parses argv (with --config FILE) into config and validates it. Never throws.
ParseResult parse_command_line(int argc, const char* const* argv, ControllerConfig& config);

}  // namespace ilogmr::controller
