// Statistics of the control tick's compute time: a window summarised at every status message
// (last / p99 / max) and a whole-run histogram (p50 / p99 / max at exit). Both are sized at
// construction; adding a sample and summarising never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ilogmr::controller {

//! Summary of a set of compute times [us].
struct TickSummary {
  std::int64_t count = 0;  //!< [-] samples summarised
  double last_us = 0.0;    //!< [us] newest sample
  double p50_us = 0.0;     //!< [us] median (nearest rank)
  double p99_us = 0.0;     //!< [us] 99th percentile (nearest rank)
  double max_us = 0.0;     //!< [us] maximum
};

//! [-] nearest-rank index of quantile q (0 < q <= 1) in n sorted samples: ceil(q n) - 1.
std::size_t nearest_rank_index(double q, std::size_t n);

//! Compute times of the current status window. Keeps the first `capacity` samples of a window
//! for the percentiles; last and max cover every sample. Control thread only.
class TickWindow {
 public:
  //! capacity [-]: samples kept per window (allocated here, once).
  explicit TickWindow(std::size_t capacity);
  //! Records one compute time [us].
  void add(double us);
  //! Summarises the window and starts a new one (p50/p99 by nth_element on a preallocated copy).
  TickSummary take();

 private:
  std::vector<double> samples_;
  std::size_t size_ = 0;
  std::int64_t count_ = 0;
  double last_ = 0.0;
  double max_ = 0.0;
};

//! Whole-run histogram with bins of bin_us up to max_us, plus an overflow bin and the exact
//! maximum. Percentiles are exact to one bin. Control thread only (copy it out to read).
class TickHistogram {
 public:
  //! bin_us [us] bin width, max_us [us] upper end of the last regular bin.
  explicit TickHistogram(double bin_us = 1.0, double max_us = 50000.0);
  //! Records one compute time [us].
  void add(double us);
  //! Quantile q in (0, 1] [us]: the upper edge of the bin holding the nearest-rank sample
  //! (the exact maximum when it falls in the overflow bin).
  double quantile(double q) const;
  //! Summary of everything recorded.
  TickSummary summary() const;
  //! [-] samples recorded.
  std::int64_t count() const { return count_; }

 private:
  double bin_us_;
  std::vector<std::int64_t> bins_;  // last one is the overflow bin
  std::int64_t count_ = 0;
  double last_ = 0.0;
  double max_ = 0.0;
};

}  // namespace ilogmr::controller
