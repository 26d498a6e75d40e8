// Incremental standardization (Welford) of every stored dimension, and a non-blocking
// snapshot of it for the reading thread (a sequence lock over atomics).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "ilogmr/options.hpp"

namespace ilogmr {

//! Dimensions of one stored sample, x then y.
inline constexpr int kMaxJointDim = kMaxStateDim + kMaxOutputDim;

//! Welford's running mean and variance per dimension. Single thread.
class Standardizer {
 public:
  explicit Standardizer(int dim = 0);
  void reset(int dim);  //!< keeps set_units()
  //! Fixed scales (Options::state_unit, output_unit): scale(d) is first_unit for d < split and
  //! rest_unit from split on, where that unit is > 0; the data's scale where it is 0.
  void set_units(int split, double first_unit, double rest_unit);
  void add(const double* v);                                               //!< one sample of dim() values
  int dim() const { return dim_; }                                         //!< [-]
  std::size_t count() const { return count_; }                             //!< [-] samples seen
  double mean(int d) const { return mean_[static_cast<std::size_t>(d)]; }  //!< running mean
  double variance(int d) const;                                            //!< population variance (0 before 2 samples)
  double stddev(int d) const;                                              //!< sqrt(variance)
  //! The scale used to standardize: its unit (set_units), else stddev, or 1 where the dimension is
  //! (numerically) constant, so constant dimensions map to 0 instead of dividing by ~0.
  double scale(int d) const;

 private:
  int dim_ = 0;
  int split_ = 0;
  double first_unit_ = 0.0, rest_unit_ = 0.0;
  std::size_t count_ = 0;
  std::array<double, kMaxJointDim> mean_{};
  std::array<double, kMaxJointDim> m2_{};
};

//! The scale rule of Standardizer::scale() from a mean and a variance.
double standardization_scale(double mean, double variance);

//! A consistent copy of the statistics: count samples, their mean and scale per dimension.
struct StatisticsSnapshot {
  std::size_t count = 0;                     //!< [-] samples the statistics cover (visible prefix)
  std::array<double, kMaxJointDim> mean{};   //!< per dimension, raw units
  std::array<double, kMaxJointDim> scale{};  //!< per dimension, raw units (> 0)
};

//! Single-writer, single-reader publication of StatisticsSnapshot without locks: the
//! writer never waits, the reader retries while a write is in progress (a few ns).
class PublishedStatistics {
 public:
  explicit PublishedStatistics(int dim = 0) : dim_(dim) {}
  void set_dim(int dim) { dim_ = dim; }
  void publish(const Standardizer& s);       //!< writer thread
  void read(StatisticsSnapshot& out) const;  //!< reader thread; never blocks the writer

 private:
  int dim_ = 0;
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::size_t> count_{0};
  std::array<std::atomic<double>, kMaxJointDim> mean_{};
  std::array<std::atomic<double>, kMaxJointDim> scale_{};
};

}  // namespace ilogmr
