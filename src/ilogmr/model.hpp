// The ILO-GMR model (paper section II, Algorithm 1): a sample store with one neighbour index
// per framing, and a prediction that fits a local GMM per framing and blends the GMRs.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "ilogmr/options.hpp"

namespace ilogmr {

enum class Status : int {
  kOk = 0,
  kEmptyStore,       //!< nothing stored: no prediction (output is zero)
  kInvalidInput,     //!< NaN/Inf or wrong size: rejected, nothing stored or predicted
  kStoreFull,        //!< Options::capacity reached: the sample was not stored
  kNumericalFailure, //!< every framing failed (degenerate data): output is zero
};
const char* to_string(Status s);

//! Per-framing diagnostics of one prediction.
struct FramingResult {
  std::array<double, kMaxOutputDim> prediction{};  //!< y_f(x_q), raw output units
  double error = 0.0;       //!< [rad] E_f, mean training angle error on its own N points
  double weight = 0.0;      //!< [-] normalised w_f / sum(w)
  int neighbors = 0;        //!< [-] points in the local set (min(N, size))
  int em_iterations = 0;    //!< [-] EM iterations run
  bool ok = false;          //!< false if this framing was skipped (numerical failure)
};

//! Output of predict(); owned by the caller, written in place, never resized.
struct Prediction {
  std::array<double, kMaxOutputDim> mean{};  //!< blended E[y|x_q], raw output units
  //! Blended Cov[y|x_q], raw units squared, row-major output_dim x output_dim.
  std::array<double, kMaxOutputDim * kMaxOutputDim> covariance{};
  std::array<FramingResult, kMaxFramings> framings{};
  int num_framings = 0;     //!< [-]
  std::size_t store_size = 0;  //!< [-] samples visible to this prediction
  double compute_us = 0.0;  //!< [us] wall time of the call
};

//! Thread-safety: one writer thread may call insert() while one reader thread calls
//! predict(); neither blocks the other (the store is append-only with a published size,
//! kd-trees are rebuilt on the writer's thread and swapped in). Everything else:
//! one thread at a time. predict() never allocates.
class Model {
 public:
  explicit Model(const Options& options);  //!< validates; throws std::invalid_argument
  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  //! Stores one sample (x: state_dim values, y: output_dim values). Rejects NaN/Inf with
  //! kInvalidInput. Usable by the next predict(). Writer thread; may allocate.
  Status insert(const double* x, const double* y);

  //! Algorithm 1 steps i-vii at x_q (state_dim values). Reader thread; never allocates.
  Status predict(const double* x_query, Prediction& out);

  //! Predict with a given framing set restricted to one framing index (others ignored).
  Status predict_single_framing(const double* x_query, int framing, Prediction& out);

  std::size_t size() const;         //!< samples stored (any thread)
  const Options& options() const;   //!< validated options
  //! Current standardization (Welford) over all stored samples, x then y; writer thread.
  void statistics(double* mean, double* stddev) const;
  //! Forget the warm-start mixtures (the next predict starts EM from k-means++).
  void reset_warm_start();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilogmr
