// ILO-GMR configuration: one struct, defaults from the paper, validated once at start-up.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace ilogmr {

//! Compile-time ceilings that size the preallocated workspace (the hot path never allocates).
inline constexpr int kMaxFramings = 4;     //!< framings per model (the arm uses 3)
inline constexpr int kMaxStateDim = 32;    //!< dimensions of x (SARCOS: 21)
inline constexpr int kMaxOutputDim = 8;    //!< dimensions of y (SARCOS: 7)
inline constexpr int kMaxComponents = 8;   //!< Gaussians per local mixture
inline constexpr int kMaxNeighbors = 65536;  //!< local points per framing (N)

//! Which state dimensions each framing's GMR conditions on (its prediction y_f and its
//! training angle error E_f). The local GMM is always fitted on all dimensions (x and y) of
//! the framing's N local points; this only selects the input block of the regression.
//!
//! The paper is ambiguous here ("The GMR is presented the full dataset in all the
//! dimensions, the framing only affects which points is used as input"). Conditioning on all
//! state dimensions (kAllDims, the literal reading) makes every framing regress its own local
//! points well, so E_f is small for every framing and w_f = 1 / (0.001 + E_f) does not pick
//! the framing in which the task is consistent (measured: weights ~1/3 each on the arm). With
//! kFramingDims, E[y | x_f] uses the marginal of the same mixture over [x_f, y]: a framing in
//! which the demonstrations disagree has a large E_f and loses its weight.
//!
//! kFramingOwnDims also leaves out the dimensions that every framing shares (on the arm the
//! object's position): they still select the neighbours (they tell the tasks apart), but with
//! them in the input, framings that differ by a linear change of coordinates (on the arm
//! [hand, object] and [hand - object, object]) give the same regression and the same E_f.
enum class Conditioning : int {
  kFramingDims = 0,     //!< E[y | x_f], x_f the framing's dimensions (default)
  kAllDims = 1,         //!< E[y | x], all state dimensions (paper-literal)
  kFramingOwnDims = 2,  //!< E[y | x_f'], x_f' the framing's dimensions not in every framing
};

//! Whether a framing's weight also reflects how well x_q fits that framing's local data (see
//! Options::density_weighting). All kinds but kOff are a DEVIATION from Algorithm 1 step vi.
enum class DensityWeighting : int {
  kOff = 0,       //!< w_f from E_f only (the paper)
  kAbsolute = 1,  //!< w_f *= p(x_q | lambda_f)^power, the local mixture's density of x_q
  kRelative = 2,  //!< w_f *= min(1, p(x_q | lambda_f) / p_typ,f)^power, p_typ,f the geometric mean density of the local points
};

struct Options {
  int state_dim = 8;          //!< [-] dimensions of the state x
  int output_dim = 2;         //!< [-] dimensions of the output y (a velocity for motor tasks)
  //! [-] N, local points per framing. DEVIATION from the paper's N = 200 (tuned on SARCOS;
  //! "results degrade very slowly when moving away from these parameters"), chosen on the arm
  //! together with covariance_regularization (see there for the figures): 500 with 1e-4. With
  //! N = 500 each framing's local set spans all five demonstrations of a task (4.6-5.0 of them at
  //! the demonstrated states, 3.4-4.6 at N = 200; ilogmr-example-rollout --seed 1 --diagnose), so
  //! E_f tests whether they all agree in that framing: for task 1 hand-object's E_f becomes the
  //! smallest (0.056 against 0.092 / 0.129; at N = 200 0.047 against 0.038 / 0.047). Above ~600 the
  //! local sets reach into other tasks (task 4 in-area falls: N 700 82 %, N 1000 50 %). The tick
  //! cost grows about linearly (controller tick p50 ~180 us at 200, ~400 us at 500).
  int num_neighbors = 500;
  int num_components = 2;     //!< [-] M, Gaussians in each local mixture (paper: 2 or 3)
  //! Framings: each a list of state-dimension indices used for the neighbour search.
  //! Empty means one framing over all state dimensions.
  std::vector<std::vector<int>> framings;
  //! [-] EM iteration cap when EM starts from k-means++ (k-means has done most of the work;
  //! on both ilogmr-bench cases 10 gives the same accuracy as 20 or 50, with a shorter tail).
  int em_max_iterations = 10;
  //! [-] EM iteration cap when EM starts from the previous call's mixture (warm_start): EM
  //! then continues across consecutive calls, so its iterations accumulate over ticks.
  int em_max_iterations_warm = 2;
  //! [-] stop when the mean log-likelihood per point gains less (scikit-learn's default).
  double em_tolerance = 1e-3;
  int kmeans_iterations = 5;         //!< [-] Lloyd iterations after k-means++ seeding
  //! [-] added to covariance diagonals, standardized units (a ridge on the local regression).
  //! Within a neighbourhood some dimensions are nearly constant (on the arm: the object's
  //! position, one per demonstration), and a tiny value (1e-4) lets Sigma_xx^-1 amplify a new
  //! object position so that the hand flies off; a large one (0.05) flattens the local slopes
  //! (the hand no longer homes on the object). With kFramingDims 1e-2 was the best compromise.
  //! With kFramingOwnDims (the default) the object's position is no longer a GMR input, and
  //! 1e-2 (0.1 standard deviation, ~3 cm of hand position) hides the converging field near the
  //! object (the hand-object framing's E_f rises there and the wrong framings win). Measured
  //! (ilogmr-example-rollout, seeds 1-4, mean in-area success per task 1/2/3/4, power 2):
  //! 1e-2 48/98/60/99 %, 1e-3 63/90/83/96 %; through the processes (ilogmr-experiment) seed 1
  //! 45/90/85/80 % -> 45/95/95/85 %, seed 2 35/75/95/100 % -> 75/65/95/95 %.
  //! Tuned again with num_neighbors, with the E_f memory (rollout seeds 1-4, mean in-area /
  //! outside success per task 1/2/3/4, worst degradation ratio): N 200 / 1e-3 (the previous
  //! defaults) 66/98/92/100 / 32/80/42/95, 1.04; 200 / 1e-4 71/92/92/96 / 35/75/52/90, 1.29;
  //! 300 / 1e-3 70/99/90/100 / 28/90/48/100; 300 / 5e-4 79/99/95/100 / 32/92/52/100; 300 / 1e-4
  //! 80/99/98/99 / 48/88/70/100; 350 / 1e-4 85/99/98/100 / 45/85/72/100; 350 / 3e-5 85/99/99/99 /
  //! 52/88/78/100; 400 / 1e-4 86/99/91/99 / 52/88/68/100; 500 / 1e-4 89/100/98/96 / 65/92/68/98,
  //! 1.23; 500 / 3e-4 85/100/98/96 / 62/92/72/98, 1.31; 700 / 1e-4 79/100/96/82; 1000 / 1e-4
  //! 60/100/94/50.
  //! Through the processes (ilogmr-experiment seeds 1-3, --controller-arg; in-area / outside
  //! success summed over tasks and seeds, targets met of 39): 200 / 1e-3 1020 / 680, 26; 300 /
  //! 1e-3 1075 / 740, 25; 350 / 1e-4 1070 / 830, 24; 350 / 3e-5 1070 / 840, 26; 500 / 1e-4
  //! 1105 / 840, 28; 500 / 3e-4 1105 / 840, 26. On seeds 4 and 5, not used for the choice, 500 /
  //! 1e-4 meets 19 of 26 targets (200 / 1e-3: 16), the README has the tables.
  double covariance_regularization = 1e-4;
  //! Input block of each framing's GMR (see Conditioning). kFramingOwnDims by measurement on the
  //! arm (ilogmr-example-rollout, seeds 1-4, 20 in-area runs per task; with the teacher's onset
  //! and framing_weight_power 2): E_f per framing then differs 2-3x on tasks 2-4 instead of
  //! 1.5x, and task 2 in-area success rises from 40-70 % (kFramingDims) to 95-100 %.
  Conditioning conditioning = Conditioning::kFramingOwnDims;
  //! Start EM from this framing's previous mixture (re-expressed in the current
  //! standardization) when it is finite and each component explains at least one point of
  //! the new local set; otherwise from k-means++.
  bool warm_start = true;
  std::uint64_t seed = 0x1105eedULL; //!< k-means++ seed; every predict re-seeds, so it is deterministic
  //! [-] > 0: each framing's weight uses the running mean of its E_f over its last this-many
  //! predictions (a cumulative mean until then, an exponential one after; forgotten by
  //! Model::reset_warm_start, which the controller calls at each new episode) instead of this
  //! prediction's E_f alone. 0: the paper's per-prediction E_f. DEVIATION from step vi when > 0,
  //! in the direction of the paper's future work ("an attention system dependent on what was
  //! attended previously ... guaranteeing smoothness and stability"): a single E_f is a noisy
  //! estimate from ~4 demonstrations at one state, and a framing that is wrong for the task can
  //! look consistent for a few ticks (where the wrong framing's trajectories happen to run
  //! parallel) and take the arm off. The mean E_f over the reproduction so far asks which framing
  //! has made the demonstrations consistent along the way. 100 predictions = 1 s at 100 Hz.
  //! Measured (ilogmr-example-rollout, seeds 1-4, mean in-area / outside success per task 1/2/3/4,
  //! framing_weight_power 2): 0 62/90/82/96 % / 25/60/35/58 %; 50 61/96/94/100 / 30/70/35/88;
  //! 100 66/98/92/100 / 32/80/42/95; 200 70/98/89/100 / 32/82/38/98; 400 and 100000 (the whole
  //! episode) the same as 200 within 3 points. Through the processes (ilogmr-experiment seeds 1-3,
  //! success summed over the 4 tasks and 3 seeds, in-area / outside; worst degradation ratio):
  //! 0 1005 / 530 %, 1.57; 50 1015 / 670, 1.45; 100 1020 / 680, 1.13; 200 985 / 650, 1.12;
  //! 100 with framing_weight_power 3 1010 / 780, 1.25 (task 4 in-area 85 % on seed 1), with
  //! power 1 (the paper's) 940 / 450, 1.28.
  //! Tried with it and not kept (rollout measure, memory 200): framing_weight_power 3 68/98/91/95 /
  //! 32/88/42/100 and 4 66/99/91/98 / 28/95/45/100 (in-area no better, a larger deviation); the
  //! product of the framings' Gaussians N(y_f, Cov_f / w_f) in place of the weighted mean (as
  //! frames are combined in the paper's reference [1]) 69/94/98/99 / 28/80/32/80; an E_f that
  //! sees speed (the optical-flow angle between (y_hat, c) and (y, c), c = 0.5 x the RMS speed)
  //! 72/86/84/100 / 35/78/40/92; covariance_regularization 3e-3 60/95/81/99 / 20/88/35/92.
  //! With memory 100 (the default; 66/98/92/100 / 32/80/42/95; each variant but the last in a
  //! private build, with --components 3 for the last): a resting demonstrated sample
  //! counted as evidence (a predicted speed s where the target rests costs pi/2 x min(1, s / (0.3 x
  //! the RMS speed)), not skipped) 71/95/92/100 / 35/75/42/95; skipping targets slower than 5 % or
  //! 15 % of the RMS speed (not 0.1 %) the same within 2 points; the blended command rescaled to a
  //! speed blended with weights from each framing's speed error (1 / (0.001 + mean | |y_hat| - |y|
  //! | / RMS)^2) 74/95/91/100 / 25/80/40/95 (the speed errors hardly differ between framings);
  //! num_components 3 56/89/85/94 / 15/65/30/92.
  int framing_error_memory = 100;
  double framing_error_floor = 0.001;  //!< [rad] w_f = 1 / (floor + E_f), paper Algorithm 1 step vi
  //! [-] w_f = (1 / (floor + E_f))^power. DEVIATION from the paper's step vi (power 1): the
  //! angle errors of the framings differ only 2-3x, so with power 1 the wrong framings keep
  //! ~50 % of the blend. Measured on the arm (ilogmr-example-rollout, covariance_regularization
  //! 1e-2, seeds 1-4, mean in-area success per task 1/2/3/4): power 1 46/88/54/99 %, power 2
  //! 48/98/60/99 %, power 3 44/99/63/100 %, power 5 40/99/60/99 %; at 1e-3 power 3 gives
  //! 60/96/85/94 % (2: 63/90/83/96 %) and through the processes it was no better (seed 1 worse).
  //! The smaller deviation is kept. 1 gives the paper's formula.
  double framing_weight_power = 2.0;
  //! A framing's E_f is a training error on its own N points: it cannot tell that x_q lies far
  //! from them (an out-of-range start), so a framing in which the current state is unlike any
  //! demonstration keeps its weight. DEVIATION from step vi when not kOff: w_f is also multiplied
  //! by a density of x_q under the framing's local mixture, marginal over its conditioning
  //! dimensions (standardized units; comparable when the framings condition on the same number of
  //! dimensions, as on the arm), see DensityWeighting; computed in the log domain. Off by
  //! measurement: through the processes (ilogmr-experiment, seeds 1/2/3, in-area and outside
  //! success summed over the 4 tasks, max degradation ratio per seed) off 320/330/355 % in-area,
  //! 240/180/110 % outside, ratios 0.95/0.81/1.57; kAbsolute power 2: 320/335/350 %,
  //! 290/200/250 %, 1.18/0.91/0.91 (task 1 and task 4 ratios 1.11/1.18 on seed 1, met when off);
  //! power 1: 330/305/345 %, 270/200/220 %; power 2 with density_log_cap 0: 325/295/355 %,
  //! 250/200/160 %; power 2 with framing_weight_power 3: 330/335/350 %, 290/220/250 %, but the
  //! task 4 ratio on seed 1 1.30. In every variant targets met when off become missed (seed 1
  //! task 1/4 ratios, seed 2 task 4 and seed 3 task 3 in-area 95 -> 90 %). (Measured with the
  //! default changed in a private build; the controller now has --density and --density-power,
  //! and the README has the figures with the E_f memory.) Outside success
  //! rises (task 2 30-70 % -> 80-100 %), in-area does not, and the density favours the
  //! hand-start framing at the start (every demonstration starts at hand-start 0, a tight local
  //! set). In the rollout (ilogmr-example-rollout seeds 1-3, sums of
  //! the per-task means in-area / outside) off 965/560, kAbsolute power 1 960/700, power 2
  //! 960/730, power 3 915/750, kRelative power 1 920/660, power 2 895/610; a density over all 8
  //! state dimensions 700/390; clamping x_q to the local points' range 940/720 (with power 2).
  //! Measured again with framing_error_memory 100 (rollout seeds 1-4, mean in-area / outside per
  //! task 1/2/3/4; off 66/98/92/100 / 32/80/42/95): kAbsolute power 1 65/100/81/100 / 25/98/58/95,
  //! power 2 70/95/69/100 / 22/95/65/92, kRelative power 1 58/98/69/100 / 28/90/32/78. Task 2 then
  //! succeeds outside, but task 3 in-area falls: at the start every demonstration sits at
  //! hand-start 0, so that framing's local set is tight and in support there, and it takes the
  //! lead for the first ticks. With num_neighbors 500 and covariance_regularization 1e-4 (the
  //! defaults; through the processes, seeds 1-3, in-area / outside summed, targets met of 39):
  //! off 1105 / 840, 28; kAbsolute power 1 1055 / 820, 27; power 2 990 / 800, 25.
  DensityWeighting density_weighting = DensityWeighting::kOff;
  double density_weight_power = 1.0;  //!< [-] exponent of the density factor (density_weighting)
  //! [-] kAbsolute: log p(x_q | lambda_f) is capped at this value (standardized units) before the
  //! factor, so a query well inside every framing's data leaves the weights to E_f and only a
  //! query in a low-density region loses weight (a tight local set earns no bonus). +inf: no cap.
  double density_log_cap = std::numeric_limits<double>::infinity();
  std::size_t capacity = 1u << 20;   //!< [-] maximum samples stored (the store never reallocates)
  int brute_force_tail = 1024;       //!< [-] newest samples searched by brute force before a tree rebuild
  //! With a single framing E_f does not change the blended output, so it is skipped unless this is set.
  bool compute_single_framing_error = false;

  //! Throws std::invalid_argument naming the field and the broken constraint, e.g.
  //! "Options::num_neighbors must be >= num_components (got 1 < 2)".
  void validate() const;
  //! The framings actually used (fills in the all-dimensions default).
  std::vector<std::vector<int>> effective_framings() const;
};

}  // namespace ilogmr
