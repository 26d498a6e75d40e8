// The ILO-GMR model (paper section II, Algorithm 1): a sample store with one neighbour index
// per framing, and a prediction that fits a local GMM per framing and blends the GMRs.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "ilogmr/options.hpp"

namespace ilogmr {

enum class Status : int {
  kOk = 0,
  kEmptyStore,        //!< nothing stored: no prediction (output is zero)
  kInvalidInput,      //!< NaN/Inf or wrong size: rejected, nothing stored or predicted
  kStoreFull,         //!< Options::capacity reached: the sample was not stored
  kNumericalFailure,  //!< every framing failed (degenerate data): output is zero
};
const char* to_string(Status s);

//! Per-framing diagnostics of one prediction.
struct FramingResult {
  std::array<double, kMaxOutputDim> prediction{};  //!< y_f(x_q), raw output units
  //! [rad] E_f, mean training angle error on its own N points (points whose demonstrated
  //! output is below 1e-3 of the store's RMS output norm are skipped: no direction; see
  //! src/ilogmr/README.md#deviation-resting-samples).
  //! -1 when not computed (a single framing, unless Options::compute_single_framing_error).
  double error = 0.0;
  //! [standardized units] s_f, the RMS spread, in the framing's conditioning dimensions, of the
  //! goals (each demonstration's newest visible sample) of the demonstrations that every usable
  //! framing's local set draws from, pooled and weighed by their local points; -1 when not
  //! computed (Options::goal_consistency off, one framing, or all local sets from one
  //! demonstration: then no framing's weight has the goal factor).
  double goal_spread = -1.0;
  double weight = 0.0;  //!< [-] normalised w_f / sum(w) (1 for a lone framing)
  //! [1/s] the approach rate the stable end enforced on prediction (Options::stable_end); 0: none.
  double stable_end_rate = 0.0;
  //! [1/s] the rate |y_f| / max(s_f, |c|) of the path attraction applied to prediction
  //! (Options::path_attraction); 0: none.
  double path_attraction_rate = 0.0;
  int neighbors = 0;          //!< [-] points in the local set (min(N, size))
  int em_iterations = 0;      //!< [-] EM iterations run
  int kmeans_updates = 0;     //!< [-] Lloyd centre updates of a k-means++ start (0 when warm-started)
  bool warm_started = false;  //!< EM started from the previous call's mixture (else k-means++)
  bool ok = false;            //!< false if this framing was skipped (numerical failure)
};

//! Output of predict(); owned by the caller, written in place, never resized.
struct Prediction {
  std::array<double, kMaxOutputDim> mean{};  //!< blended E[y|x_q], raw output units
  //! Blended Cov[y|x_q], raw units squared, row-major output_dim x output_dim: the
  //! weight-average sum(w_f Cov_f[y|x_q]) / sum(w_f) of the framings' GMR covariances.
  std::array<double, kMaxOutputDim * kMaxOutputDim> covariance{};
  std::array<FramingResult, kMaxFramings> framings{};
  int num_framings = 0;        //!< [-]
  std::size_t store_size = 0;  //!< [-] samples visible to this prediction
  double compute_us = 0.0;     //!< [us] wall time of the call
};

//! Thread-safety: one writer thread may call insert()/insert_batch() while one reader
//! thread calls predict()/predict_single_framing()/neighbors(); the reader never waits for
//! the writer. The store is append-only in fixed chunks; the statistics and the visible
//! size are published together through a sequence lock; a prediction sees exactly the
//! samples its statistics cover. Each framing's kd-tree covers a prefix of the store and
//! the newest samples (at most Options::brute_force_tail) are scanned; when the tail grows
//! past that, insert() rebuilds the trees on the writer's thread (about 20 ms per framing
//! at 44k samples of 21 dims) into a second slot and swaps it in; before reusing a slot it
//! waits for a reader still searching it (at most one search). size() and sample() may be
//! called from any thread. Everything else: one thread at a time. predict() never allocates.
//!
//! Results are deterministic: the local sets are the canonical N smallest (distance, row)
//! pairs, whatever the tree shapes, and EM re-seeds k-means++ on every cold start. With
//! warm_start the output also depends on the previous queries (through the mixtures).
class Model {
 public:
  explicit Model(const Options& options);  //!< validates; throws std::invalid_argument
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  //! Stores one sample (x: state_dim values, y: output_dim values) of demonstration
  //! `demonstration` (any id; the samples of one demonstration share it, in their order; see
  //! Options::goal_consistency). Rejects NaN/Inf with kInvalidInput. Usable by the next
  //! predict(). Writer thread; may allocate.
  Status insert(const double* x, const double* y, std::int64_t demonstration = 0);

  //! Stores `count` samples (xs: count x state_dim, ys: count x output_dim, row-major) and
  //! rebuilds the neighbour trees once at the end. Invalid samples are skipped; returns the
  //! first non-ok status (kStoreFull stops). inserted (nullable): samples stored. All samples
  //! belong to demonstration `demonstration` (as insert()). Writer thread.
  Status insert_batch(const double* xs, const double* ys, std::size_t count, std::size_t* inserted = nullptr,
                      std::int64_t demonstration = 0);

  //! Algorithm 1 steps i-vii at x_q (state_dim values). Reader thread; never allocates.
  Status predict(const double* x_query, Prediction& out);

  //! Predict with a given framing set restricted to one framing index (others ignored).
  //! Only out.framings[framing] is filled (weight 1). Reader thread; never allocates.
  Status predict_single_framing(const double* x_query, int framing, Prediction& out);

  //! The local set of framing f at x_q: up to min(capacity, N) stored rows nearest in the
  //! framing's dimensions (standardized units), sorted by (squared distance, row).
  //! visible (nullable): store size the search saw. Returns the count, or -1 on bad input.
  //! Reader thread (shares predict()'s workspace); never allocates.
  int neighbors(const double* x_query, int framing, std::size_t* indices, double* sq_distances, int capacity,
                std::size_t* visible = nullptr);

  //! Copies stored sample i (i < size()) into x (state_dim) and y (output_dim), either
  //! nullable. False if i is out of range. Any thread.
  bool sample(std::size_t i, double* x, double* y) const;

  std::size_t size() const;                               //!< samples stored (any thread)
  const Options& options() const;                         //!< validated options
  const std::vector<std::vector<int>>& framings() const;  //!< effective framings
  //! Current standardization (Welford) over all stored samples, x then y; writer thread.
  void statistics(double* mean, double* stddev) const;
  //! Forget the per-framing state of the previous predictions: the warm-start mixtures (the next
  //! predict starts EM from k-means++) and the E_f memory (Options::framing_error_memory). Call it
  //! at the start of each episode. Reader thread.
  void reset_warm_start();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilogmr
