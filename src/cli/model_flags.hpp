// The model's command-line flags, shared by every program that builds an ilogmr::Model (the
// controller, the rollout, the SARCOS benchmark): one name, one help text per Options field.
#pragma once

#include <string>

#include "ilogmr/options.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace ilogmr::cli {

//! Adds the flags that change the model and binds them to `o`; the current values of `o` are the
//! defaults shown by --help. The flags (a configuration file read by CLI11 uses the same names
//! without the dashes):
//!   --num-neighbors                  num_neighbors
//!   --num-components                 num_components
//!   --covariance-regularization      covariance_regularization
//!   --conditioning own|all           conditioning (kFramingOwnDims, kAllDims)
//!   --framing-error-memory           framing_error_memory
//!   --framing-error-every            framing_error_every
//!   --framing-weight-power           framing_weight_power
//!   --em-max-iterations              em_max_iterations
//!   --em-max-iterations-warm         em_max_iterations_warm
//!   --em-tolerance                   em_tolerance
//!   --warm-start, --no-warm-start    warm_start
//! After parsing, `o.validate()` runs (as the app's final callback, which the caller must not
//! replace); a broken constraint fails the parse with Options::validate()'s message. `o` must
//! outlive the parse.
void add_model_flags(CLI::App& app, Options& o);

//! Adds --framings paper|all for the arm's 8-D state: paper = the paper's F1, F2, F3
//! (arm::paper_framings()), all = one framing over all 8 dimensions (arm::all_dims_framing()).
//! Returns the option (e.g. for excludes()).
CLI::Option* add_arm_framings_flag(CLI::App& app, Options& o);

//! Flag value of a conditioning ("own", "all").
std::string conditioning_name(Conditioning c);
//! Flag value of the arm framings in `o` ("paper", "all", or "custom" for any other set).
std::string arm_framings_name(const Options& o);

}  // namespace ilogmr::cli
