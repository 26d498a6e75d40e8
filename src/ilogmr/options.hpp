// ILO-GMR configuration: one struct, defaults from the paper, validated once at start-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ilogmr {

//! Compile-time ceilings that size the preallocated workspace (the hot path never allocates).
inline constexpr int kMaxFramings = 4;     //!< framings per model (the arm uses 3)
inline constexpr int kMaxStateDim = 32;    //!< dimensions of x (SARCOS: 21)
inline constexpr int kMaxOutputDim = 8;    //!< dimensions of y (SARCOS: 7)
inline constexpr int kMaxComponents = 8;   //!< Gaussians per local mixture
inline constexpr int kMaxNeighbors = 65536;  //!< local points per framing (N)

struct Options {
  int state_dim = 8;          //!< [-] dimensions of the state x
  int output_dim = 2;         //!< [-] dimensions of the output y (a velocity for motor tasks)
  int num_neighbors = 200;    //!< [-] N, local points per framing (paper: 200)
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
  double covariance_regularization = 1e-4;  //!< [-] added to covariance diagonals, standardized units
  //! Start EM from this framing's previous mixture (re-expressed in the current
  //! standardization) when it is finite and each component explains at least one point of
  //! the new local set; otherwise from k-means++.
  bool warm_start = true;
  std::uint64_t seed = 0x1105eedULL; //!< k-means++ seed; every predict re-seeds, so it is deterministic
  double framing_error_floor = 0.001;  //!< [rad] w_f = 1 / (floor + E_f), paper Algorithm 1 step vi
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
