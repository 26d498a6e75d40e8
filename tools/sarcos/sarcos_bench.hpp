// The three SARCOS protocols run on ilogmr::Model: A (k-fold accuracy), B (online stream),
// C (scale: timing only, on jittered replicas).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ilogmr/options.hpp"
#include "sarcos_data.hpp"

namespace ilogmr::sarcos {

//! Progress line on stderr ("\r" updates on a terminal, a line per 10 % otherwise).
class Progress {
 public:
  Progress(std::string label, std::size_t total);  //!< prints nothing until the first update
  void update(std::size_t done);                   //!< [-] items done so far; rate-limited
  void finish();                                   //!< final line with the elapsed time
 private:
  std::string label_;
  std::size_t total_;
  double start_s_;
  double last_s_ = -1.0;
  int last_decile_ = -1;
  bool tty_;
};

//! The benchmark's model: 21 inputs, 7 outputs, one framing over all inputs, the paper's N = 200
//! and M = 2, EM capped at 50 iterations (sklearn max_iter); every other field at the library's
//! default (covariance_regularization 1e-4 = sklearn reg_covar, em_tolerance 1e-3 = sklearn tol).
//! tools/py/local_gmr.py gets the same ridge and tolerance.
Options benchmark_options();

//! The input groups' framings: every union of the joint positions (inputs 0-6), velocities (7-13)
//! and accelerations (14-20), seven framings, q, qd, qdd, q+qd, q+qdd, qd+qdd and all 21.
std::vector<std::vector<int>> input_group_framings();

//! `o` with the input groups' framings, each framing's GMR conditioned on all 21 inputs (its
//! framing only picks its local set: a neighbourhood in positions alone still regresses on the
//! accelerations, in which the torque is linear), and every framing weighed the same
//! (framing_weight_power 0): an average of seven local models that differ in their neighbours.
//! E_f, the paper's weight, is an angle error of the torque vector, not its regression error;
//! chosen on fold 0 (tools/runner/EXPERIMENTS.md, 2026-12-24 · input groups).
Options input_group_options(Options o);

//! Protocol A settings: one model per fold, inputs and outputs standardized with the training
//! fold's statistics before insertion (the model's own standardization is then ~identity).
struct CvConfig {
  Options model = benchmark_options();  //!< N, M, EM settings (capacity: set per fold)
  int n_folds = 10;                     //!< [-] contiguous folds
  std::vector<int> folds;               //!< folds to run (empty: all)
  std::size_t max_queries = 0;          //!< [-] first Q test rows per fold (0: all)
};

//! Protocol A result.
struct CvResult {
  CvConfig config;
  std::string label;                                    //!< "paper", "tuned" or "input groups"
  std::vector<int> folds;                               //!< folds run
  std::vector<Range> test_rows;                         //!< test rows used, per fold
  std::vector<std::array<double, kOutputs>> fold_nmse;  //!< [-] per fold and joint
  std::array<double, kOutputs> nmse{};                  //!< [-] per joint, mean over folds
  std::vector<double> predictions;                      //!< raw torques, test rows of all folds in order, 7 per row
  std::vector<float> predict_us;                        //!< [us] wall time of each predict()
  std::size_t failures = 0;                             //!< [-] predict() calls that returned a non-ok status
  double mean_nmse() const;                             //!< [-] mean over the 7 joints
};

CvResult run_cv(const Dataset& data, const CvConfig& config, const std::string& label);

//! Protocol B / C: predict-then-insert over a stream of rows, raw units (the model
//! standardizes incrementally). Every call is timed.
struct StreamResult {
  int num_neighbors = 0;            //!< [-] N
  int num_components = 0;           //!< [-] M
  std::size_t samples = 0;          //!< [-] rows streamed
  std::vector<double> predictions;  //!< raw torques of each row's prediction before its insert
  std::vector<float> predict_us;    //!< [us] predict() of row i, with i rows stored
  std::vector<float> insert_us;     //!< [us] insert() of row i
  std::vector<float> pair_cpu_us;   //!< [us] thread CPU time of predict() + insert() of row i
  std::size_t failures = 0;         //!< [-] predict() calls that returned a non-ok status
};

//! `model`'s capacity is set to the stream's length.
StreamResult run_stream(const Dataset& data, const Options& model, const std::string& label);

//! Protocol C data: `replicas` copies of every row in order, each value plus Gaussian noise of
//! sd = jitter * (that column's population std). Timing only: the copies are not new data.
Dataset replicate_with_jitter(const Dataset& data, int replicas, double jitter, std::uint64_t seed);

//! Percentiles of per-call timings over index range [begin, end).
struct TimingStats {
  std::size_t begin = 0, end = 0;              //!< [-] index window (= store sizes of the calls)
  double p50 = 0, p99 = 0, max = 0, mean = 0;  //!< [us]
};
TimingStats timing_stats(const std::vector<float>& us, std::size_t begin, std::size_t end);
//! Same, for predict + insert of each index.
TimingStats pair_stats(const std::vector<float>& a, const std::vector<float>& b, std::size_t begin, std::size_t end);

}  // namespace ilogmr::sarcos
