#include "cli/model_flags.hpp"

#include <stdexcept>

#include <CLI/CLI.hpp>

#include "protocol/arm_features.hpp"

namespace ilogmr::cli {

std::string conditioning_name(Conditioning c) { return c == Conditioning::kAllDims ? "all" : "own"; }

std::string arm_framings_name(const Options& o) {
  if (o.framings == arm::paper_framings()) return "paper";
  if (o.framings == arm::all_dims_framing()) return "all";
  return "custom";
}

void add_model_flags(CLI::App& app, Options& o) {
  app.add_option("--num-neighbors", o.num_neighbors, "N, local points per framing")->capture_default_str();
  app.add_option("--num-components", o.num_components, "M, Gaussians per local mixture")->capture_default_str();
  app.add_option("--covariance-regularization", o.covariance_regularization,
                 "Ridge added to the local covariances' diagonals [standardized units]")
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--conditioning",
         [&o](const std::string& v) {
           o.conditioning = v == "all" ? Conditioning::kAllDims : Conditioning::kFramingOwnDims;
         },
         "What each framing's GMR conditions on: own = its dimensions that not every framing has (on the arm: "
         "not the object's), all = every state dimension (the paper-literal reading)")
      ->check(CLI::IsMember({"own", "all"}))
      ->default_str(conditioning_name(o.conditioning));
  app.add_option("--framing-error-memory", o.framing_error_memory,
                 "Framing weights from the running mean of each framing's E_f over this many predictions of the "
                 "episode (0: each prediction's own E_f, the paper's)")
      ->capture_default_str();
  app.add_option("--framing-error-every", o.framing_error_every,
                 "E_f at every this-many-th local point in store order (1: every point, the paper's)")
      ->capture_default_str();
  app.add_option("--framing-weight-power", o.framing_weight_power,
                 "w_f = (1 / (0.001 + E_f))^power (1: the paper's formula; 0: every framing weighs the same)")
      ->capture_default_str();
  app.add_flag("--goal-consistency,!--no-goal-consistency", o.goal_consistency,
               "Weigh each framing also by how alike the local demonstrations (of every framing's local set) end in "
               "it: w_f x (1 / (floor + goal spread))^2 (--no-goal-consistency: the paper's E_f alone)")
      ->default_str(o.goal_consistency ? "true" : "false");
  app.add_option("--framing-goal-floor", o.framing_goal_floor,
                 "Floor of the goal spread [its unit: the RMS standard deviation of the framings' conditioning "
                 "dimensions]: goals closer than this count as one")
      ->capture_default_str();
  app.add_flag("--stable-end,!--no-stable-end", o.stable_end,
               "Where a framing's local demonstrations all move toward their goals, its prediction approaches "
               "their mean goal as they do: a slow approach sped up to their approach speed there, a receding "
               "prediction turned toward the goal (--no-stable-end: the paper's GMR alone)")
      ->default_str(o.stable_end ? "true" : "false");
  app.add_flag("--path-attraction,!--no-path-attraction", o.path_attraction,
               "Pull each framing's prediction, across its direction, toward the demonstrated path near the query "
               "(the mean of its 8 nearest local samples moving the same way) at |y_f| / the local set's spread, "
               "at most |y_f| "
               "(--no-path-attraction: "
               "the paper's GMR alone)")
      ->default_str(o.path_attraction ? "true" : "false");
  app.add_flag("--bounded-extrapolation,!--no-bounded-extrapolation", o.bounded_extrapolation,
               "Each local component's regression at the query no farther out than its 95 % ellipsoid: off the local "
               "data a framing predicts what the data's edge does (--no-bounded-extrapolation: the paper's GMR)")
      ->default_str(o.bounded_extrapolation ? "true" : "false");
  app.add_option("--state-unit", o.state_unit,
                 "Standardize every state dimension by this fixed scale [raw units of the state]: the search is "
                 "Euclidean, and no task's model moves with other tasks' data (0: each dimension by its own "
                 "standard deviation over the store, the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--output-unit", o.output_unit,
                 "Standardize every output dimension by this fixed scale [raw units of the output] (0: each by its "
                 "own standard deviation, the paper)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--local-speed-cap,!--no-local-speed-cap", o.local_speed_cap,
               "Scale each framing's prediction down to the largest speed of its local samples where it is faster "
               "(--no-local-speed-cap: the paper's GMR alone)")
      ->default_str(o.local_speed_cap ? "true" : "false");
  app.add_option("--context-radius", o.context_radius,
                 "Local sets only from samples whose context (the dimensions in every framing; the arm: the "
                 "object) lies within this distance of the query's [raw units]; 0: off (the paper)")
      ->capture_default_str();
  app.add_option("--em-max-iterations", o.em_max_iterations, "EM iteration cap when EM starts from k-means++")
      ->capture_default_str();
  app.add_option("--em-max-iterations-warm", o.em_max_iterations_warm,
                 "EM iteration cap when EM starts from the previous prediction's mixture")
      ->capture_default_str();
  app.add_option("--em-tolerance", o.em_tolerance, "EM stops when the mean log-likelihood per point gains less")
      ->capture_default_str();
  app.add_flag("--warm-start,!--no-warm-start", o.warm_start,
               "Start EM from the framing's previous mixture when it fits (--no-warm-start: k-means++ every time)")
      ->default_str(o.warm_start ? "true" : "false");
  app.final_callback([&o]() {
    try {
      o.validate();
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError(std::string("invalid model options: ") + e.what(), CLI::ExitCodes::ValidationError);
    }
  });
}

CLI::Option* add_arm_framings_flag(CLI::App& app, Options& o) {
  return app
      .add_option_function<std::string>(
          "--framings",
          [&o](const std::string& v) { o.framings = v == "all" ? arm::all_dims_framing() : arm::paper_framings(); },
          "paper: the paper's F1, F2, F3; all: one framing over all 8 dimensions (the no-framing baseline)")
      ->check(CLI::IsMember({"paper", "all"}))
      ->default_str(arm_framings_name(o));
}

}  // namespace ilogmr::cli
