// SARCOS inverse-dynamics data for the benchmark: CSV loading, contiguous folds, fold scaling.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace ilogmr::sarcos {

inline constexpr int kInputs = 21;                   //!< [-] 7 positions, 7 velocities, 7 accelerations
inline constexpr int kOutputs = 7;                   //!< [-] 7 joint torques
inline constexpr int kColumns = kInputs + kOutputs;  //!< [-] columns per CSV row

//! Row-major table of samples, kColumns values per row (inputs then torques), raw units.
struct Dataset {
  std::vector<double> values;                                                      //!< rows() * kColumns values
  std::size_t rows() const { return values.size() / kColumns; }                    //!< [-] samples
  const double* row(std::size_t i) const { return values.data() + i * kColumns; }  //!< row i
};

//! Reads a headerless CSV with kColumns numbers per line, plain or gzip-compressed (by content,
//! not by name). Throws std::runtime_error naming the file and line on any malformed input.
Dataset load_csv(const std::string& path);

//! Half-open row range [begin, end).
struct Range {
  std::size_t begin = 0;                            //!< [-] first row
  std::size_t end = 0;                              //!< [-] one past the last row
  std::size_t size() const { return end - begin; }  //!< [-] rows
};

//! Contiguous fold k of n_folds over n rows: [k*n/n_folds, (k+1)*n/n_folds), integer division.
Range fold_range(std::size_t n, int k, int n_folds);

//! Per-column mean and population standard deviation of rows outside `excluded` (a fold's
//! training statistics); standardizes and un-standardizes with them.
struct FoldScaler {
  std::array<double, kColumns> mean{};    //!< raw units
  std::array<double, kColumns> stddev{};  //!< raw units; 1 where a column is constant

  static FoldScaler fit(const Dataset& data, Range excluded);  //!< statistics of the other rows
  void standardize(const double* row, double* out) const;      //!< kColumns values
  double output_raw(int j, double standardized) const {        //!< torque j back to raw units
    return standardized * stddev[kInputs + j] + mean[kInputs + j];
  }
};

//! Per-joint MSE divided by the population variance of the truth over the same rows.
//! pred: count x kOutputs; the truth is data rows [rows.begin, rows.begin + count).
std::array<double, kOutputs> nmse(const double* pred, const Dataset& data, std::size_t first_row, std::size_t count);

}  // namespace ilogmr::sarcos
