// ILO-GMR configuration: one struct, validated once at start-up. The algorithm and every
// deviation from the paper are described in src/ilogmr/README.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ilogmr {

//! Compile-time ceilings that size the preallocated workspace (the hot path never allocates);
//! Options::validate() rejects values above them.
inline constexpr int kMaxFramings = 8;       //!< framings per model; sizes the per-framing results
inline constexpr int kMaxStateDim = 32;      //!< dimensions of x; sizes query and row buffers
inline constexpr int kMaxOutputDim = 8;      //!< dimensions of y; sizes Prediction::mean and covariance
inline constexpr int kMaxComponents = 8;     //!< Gaussians per local mixture; sizes the mixtures
inline constexpr int kMaxNeighbors = 65536;  //!< local points per framing (N); bounds the workspace

//! Which state dimensions each framing's GMR conditions on (its prediction y_f and its training
//! angle error E_f). The local GMM is always fitted on all dimensions (x and y) of the framing's
//! N local points; this only selects the input block of the regression.
enum class Conditioning : int {
  //! E[y | x], all state dimensions: the paper's literal reading.
  kAllDims = 1,
  //! E[y | x_f'], x_f' the framing's dimensions that not every framing has (a lone framing keeps
  //! all its dimensions). Default. DEVIATION from the paper, see src/ilogmr/README.md#deviation-conditioning
  kFramingOwnDims = 2,
};

struct Options {
  //! [-] dimensions of the state x, in [1, kMaxStateDim]. No default: 0 must be set.
  int state_dim = 0;
  //! [-] dimensions of the output y (a velocity for motor tasks), in [1, kMaxOutputDim]. No
  //! default: 0 must be set.
  int output_dim = 0;
  //! [-] N, local points per framing. Default 500 (the paper: 200).
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-num-neighbors
  int num_neighbors = 500;
  //! [-] M, Gaussians in each local mixture. Default 2 (the paper: 2 or 3).
  int num_components = 2;
  //! Framings: each a list of distinct state-dimension indices used for the neighbour search.
  //! Default empty: one framing over all state dimensions.
  std::vector<std::vector<int>> framings;
  //! [-] EM iteration cap when EM starts from k-means++. Default 1: with warm_start the next calls
  //! continue from this mixture, so a cold start (k-means++ and its Lloyd passes) does one
  //! iteration and a new episode's first tick costs little more than a warm one (2 until
  //! 2026-12-24, 10 until 2026-12-23: tools/runner/EXPERIMENTS.md). Without warm_start every call
  //! starts cold, and a larger cap may be wanted.
  int em_max_iterations = 1;
  //! [-] EM iteration cap when EM starts from the previous call's mixture (warm_start). Default 2.
  int em_max_iterations_warm = 2;
  //! [-] EM stops when the mean log-likelihood per point gains less. Default 1e-3.
  double em_tolerance = 1e-3;
  //! [-] Lloyd iterations after k-means++ seeding. Default 5.
  int kmeans_iterations = 5;
  //! [-] ridge added to the covariance diagonals, standardized units. Default 1e-4.
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-covariance-regularization
  double covariance_regularization = 1e-4;
  //! Input block of each framing's GMR (see Conditioning). Default kFramingOwnDims.
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-conditioning
  Conditioning conditioning = Conditioning::kFramingOwnDims;
  //! Start EM from this framing's previous mixture (re-expressed in the current standardization)
  //! when it is finite and each component explains at least one point of the new local set;
  //! otherwise from k-means++. Default true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-warm-start
  bool warm_start = true;
  //! k-means++ seed; every cold start re-seeds, so results are deterministic. Default 0x1105eed.
  std::uint64_t seed = 0x1105eedULL;
  //! [predictions] > 0: each framing's weight uses the running mean of its E_f over its last
  //! this-many predictions (cumulative until then, exponential after; forgotten by
  //! Model::reset_warm_start). 0: each prediction's own E_f (the paper). Default 100.
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-error-memory
  int framing_error_memory = 100;
  //! [-] E_f over every this-many-th local point in store order (points 0, every, 2 every, ...):
  //! consecutive rows are mostly consecutive samples of one demonstration, so 2 estimates the same
  //! mean at half the cost. 1: every local point (the paper). Default 2.
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-error-every
  int framing_error_every = 2;
  //! [rad] w_f = (1 / (floor + E_f))^power, paper Algorithm 1 step vi. Default 0.001 (the paper's).
  double framing_error_floor = 0.001;
  //! [-] the power of w_f above. Default 2 (the paper: 1). 0: every framing weighs the same and E_f
  //! is not computed (unless compute_single_framing_error): an ensemble of the framings' local
  //! models, as ilogmr-sarcos's input-group framings use (tools/sarcos/README.md).
  //! DEVIATION from the paper, see src/ilogmr/README.md#deviation-weight-power
  double framing_weight_power = 2.0;
  //! Multiply each framing's weight by (1 / (framing_goal_floor + s_f))^2, s_f the spread of the
  //! goals (last samples) of the demonstrations in the framings' local sets (pooled over the
  //! framings, so every framing is judged on the same demonstrations), in its conditioning
  //! dimensions, in one unit for every framing (the RMS standard deviation of all framings'
  //! conditioning dimensions; so the framings' coordinates should share a unit, as frames of one
  //! point do): a framing is relevant where the demonstrations end alike in it. Needs demonstration ids
  //! (Model::insert); with one id for every sample it changes nothing. Default true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#goal-consistency
  bool goal_consistency = true;
  //! [units of s_f above] the floor of s_f: goals closer than this count as one. Default 0.01.
  double framing_goal_floor = 0.01;
  //! Stable end: where the demonstrations of a framing's local set all move toward their goals
  //! (their last samples; at least 90 % of the sum of |(x - g) . y| is approach), the framing's
  //! prediction is held to approach the goal g_f (their mean) as they do (rate: the least-squares
  //! rate of their samples): where (x - g_f) . y > -rate |x - g_f|^2 (a control-Lyapunov condition),
  //! y is sped up along itself where it approaches already (to rate |x - g_f|, the demonstrated
  //! approach speed from there, at most the fastest local sample), else moved along x - g_f just
  //! enough to meet the condition. For framings whose GMR conditions on output_dim
  //! dimensions that are the controlled point relative to the framing's frame, so that y is their
  //! rate (on the arm and in task spaces: hand - frame, y the hand velocity); other framings are
  //! left alone. Needs demonstration ids, like goal_consistency. Default false; the arm's
  //! (arm::model_options) and task spaces' true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#stable-end
  bool stable_end = false;
  //! Path attraction: each framing's prediction y_f is pulled, across its own direction, toward the
  //! demonstrated path near x_q (the mean p of the 8 local samples nearest x_q in the framing's own
  //! dimensions among those moving with y_f, y_i . y_f > 0): y_f -= (|y_f| / max(s_f, |c|)) c,
  //! c = e - (e . u) u, e = x_q - p, u = y_f / |y_f|, s_f the local set's RMS spread in those
  //! dimensions, so an offset from the path is taken back within about one local-set extent of
  //! travel, and past one spread the pull stays |y_f|. The framings of stable_end (y the rate of the framing's own
  //! dimensions), applied before it. Default false; the arm's (arm::model_options) and task
  //! spaces' true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#path-attraction
  bool path_attraction = false;
  //! Bounded extrapolation: at the query, each local component's regression E_k[y|x] = mu_y + L_yx u_k
  //! takes its whitened offset u_k = L_xx^-1 (x - mu_x) scaled down to at most the radius of the
  //! component's central 95 % ellipsoid (sqrt of the chi-square 0.95 quantile with dx degrees of
  //! freedom): beyond its own data a component's linear regression does not go on extrapolating,
  //! and a query off the local data gets the prediction of the data's edge. The responsibilities
  //! keep the whole offset, and E_f's training predictions (at the local points) are the plain GMR.
  //! Default false; the arm's (arm::model_options) and task spaces' true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#bounded-extrapolation
  bool bounded_extrapolation = false;
  //! Local speed cap: each framing's prediction y_f (after path attraction and the stable end) is
  //! scaled down, where needed, to the largest |y| of its local samples: a local regression asked
  //! far from its data extrapolates, and no demonstration near the framing's local set ever moved
  //! faster. Where it engages it takes precedence over the stable end's rate. Default false; the
  //! arm's (arm::model_options) and task spaces' true.
  //! DEVIATION from the paper, see src/ilogmr/README.md#local-speed-cap
  bool local_speed_cap = false;
  //! [raw units of the state] Units: when > 0, every state dimension is standardized by this one
  //! scale (its mean still the data's) instead of by its own standard deviation over the store,
  //! and with output_unit > 0 every output dimension by that one. The scales then do not move with
  //! the data: the neighbour search is the Euclidean metric of the state's unit, and the ridge, the
  //! goal floor and the local fits are the same whatever other tasks are stored, so a task's
  //! reproduction does not depend on them. For data whose inputs share one unit (the arm's and a
  //! task space's coordinates, metres; their velocities, m/s). 0: the data's per-dimension scales
  //! (the paper; SARCOS's inputs have different units). Default 0; the arm's (arm::model_options)
  //! and task spaces' 0.222 m and 0.177 m/s (output_unit), the spread of the development stores'
  //! six tasks (arm::kStateUnit, kOutputUnit).
  //! DEVIATION from the paper, see src/ilogmr/README.md#units
  double state_unit = 0.0;
  //! [raw units of the output] See state_unit. Default 0; the arm's and task spaces' 0.177 m/s.
  double output_unit = 0.0;
  //! [raw units of the context] Context gating: each framing's local set only from samples whose
  //! context (the state dimensions in every framing; on the arm the object's position) lies within
  //! this Euclidean distance of the query's, so a task does not borrow the points of another task
  //! whose context is elsewhere; the gated search then measures distances in the framing's other
  //! dimensions only (the gate has matched the context); ungated, with the context in the metric
  //! again, when fewer than num_neighbors samples are within it. 0: off
  //! (the paper; also when no dimension is in every framing). Default 0; the arm's
  //! (arm::model_options) 0.15 m, half the spacing of its scene's object regions.
  //! DEVIATION from the paper, see src/ilogmr/README.md#context-gating
  double context_radius = 0.0;
  //! [samples] maximum samples stored; the store never reallocates. Default 2^20.
  std::size_t capacity = 1u << 20;
  //! [samples] newest samples searched by brute force before the trees are rebuilt. Default 1024.
  int brute_force_tail = 1024;
  //! With a single framing E_f does not change the blended output, so it is skipped unless this
  //! is set. Default false.
  bool compute_single_framing_error = false;

  //! Throws std::invalid_argument naming the field and the broken constraint, e.g.
  //! "Options::num_neighbors must be >= num_components (got 1 < 2)".
  void validate() const;
  //! The framings actually used (fills in the all-dimensions default).
  std::vector<std::vector<int>> effective_framings() const;
};

}  // namespace ilogmr
