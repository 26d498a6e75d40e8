#include "controller/tick_stats.hpp"

#include <algorithm>
#include <cmath>

namespace ilogmr::controller {

std::size_t nearest_rank_index(double q, std::size_t n) {
  if (n == 0) return 0;
  const double rank = std::ceil(q * static_cast<double>(n));
  const auto r = static_cast<std::size_t>(std::max(1.0, rank));
  return std::min(r, n) - 1;
}

TickWindow::TickWindow(std::size_t capacity) : samples_(std::max<std::size_t>(capacity, 1) * 2, 0.0) {}

void TickWindow::add(double us) {
  const std::size_t keep = samples_.size() / 2;  // second half is the scratch for nth_element
  if (size_ < keep) samples_[size_++] = us;
  ++count_;
  last_ = us;
  max_ = std::max(max_, us);
}

TickSummary TickWindow::take() {
  TickSummary s;
  s.count = count_;
  s.last_us = last_;
  s.max_us = max_;
  if (size_ > 0) {
    const std::size_t keep = samples_.size() / 2;
    const auto first = samples_.begin() + static_cast<std::ptrdiff_t>(keep);
    std::copy(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(size_), first);
    const auto end = first + static_cast<std::ptrdiff_t>(size_);
    auto at = [&](double q) {
      const auto nth = first + static_cast<std::ptrdiff_t>(nearest_rank_index(q, size_));
      std::nth_element(first, nth, end);
      return *nth;
    };
    s.p50_us = at(0.50);
    s.p99_us = at(0.99);
  }
  size_ = 0;
  count_ = 0;
  max_ = 0.0;
  return s;
}

TickHistogram::TickHistogram(double bin_us, double max_us)
    : bin_us_(bin_us > 0.0 ? bin_us : 1.0),
      bins_(static_cast<std::size_t>(std::ceil(std::max(max_us, bin_us_) / bin_us_)) + 1, 0) {}

void TickHistogram::add(double us) {
  const double clamped = std::max(0.0, us);
  const std::size_t regular = bins_.size() - 1;
  // Bin k holds ((k) * bin, (k + 1) * bin]; 0 goes to bin 0.
  auto k = static_cast<std::size_t>(clamped <= 0.0 ? 0.0 : std::ceil(clamped / bin_us_) - 1.0);
  if (!(clamped / bin_us_ <= static_cast<double>(regular))) k = regular;  // overflow (or NaN)
  ++bins_[std::min(k, regular)];
  ++count_;
  last_ = us;
  max_ = std::max(max_, us);
}

double TickHistogram::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const auto target = static_cast<std::int64_t>(nearest_rank_index(q, static_cast<std::size_t>(count_))) + 1;
  std::int64_t seen = 0;
  const std::size_t regular = bins_.size() - 1;
  for (std::size_t k = 0; k < regular; ++k) {
    seen += bins_[k];
    if (seen >= target) return std::min(max_, static_cast<double>(k + 1) * bin_us_);
  }
  return max_;
}

TickSummary TickHistogram::summary() const {
  TickSummary s;
  s.count = count_;
  s.last_us = last_;
  s.p50_us = quantile(0.50);
  s.p99_us = quantile(0.99);
  s.max_us = max_;
  return s;
}

}  // namespace ilogmr::controller
