#include "ilogmr/standardizer.hpp"

#include <cmath>

namespace ilogmr {

double standardization_scale(double mean, double variance) {
  // A dimension whose spread is below 1e-9 of its magnitude (or exactly zero) is constant
  // for numerical purposes: dividing by its stddev would amplify rounding noise.
  const double sd = variance > 0.0 ? std::sqrt(variance) : 0.0;
  if (!(sd > 1e-9 * (1.0 + std::abs(mean))) || !std::isfinite(sd)) return 1.0;
  return sd;
}

Standardizer::Standardizer(int dim) { reset(dim); }

void Standardizer::reset(int dim) {
  dim_ = dim;
  count_ = 0;
  mean_.fill(0.0);
  m2_.fill(0.0);
}

void Standardizer::add(const double* v) {
  ++count_;
  const double n = static_cast<double>(count_);
  for (int d = 0; d < dim_; ++d) {
    const auto i = static_cast<std::size_t>(d);
    const double delta = v[d] - mean_[i];
    mean_[i] += delta / n;
    m2_[i] += delta * (v[d] - mean_[i]);
  }
}

double Standardizer::variance(int d) const {
  if (count_ < 2) return 0.0;
  const double m2 = m2_[static_cast<std::size_t>(d)];
  return m2 > 0.0 ? m2 / static_cast<double>(count_) : 0.0;
}

double Standardizer::stddev(int d) const { return std::sqrt(variance(d)); }

void Standardizer::set_units(int split, double first_unit, double rest_unit) {
  split_ = split;
  first_unit_ = first_unit;
  rest_unit_ = rest_unit;
}

double Standardizer::scale(int d) const {
  const double unit = d < split_ ? first_unit_ : rest_unit_;
  return unit > 0.0 ? unit : standardization_scale(mean(d), variance(d));
}

void PublishedStatistics::publish(const Standardizer& s) {
  const std::uint64_t q = seq_.load(std::memory_order_relaxed);
  seq_.store(q + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  for (int d = 0; d < dim_; ++d) {
    const auto i = static_cast<std::size_t>(d);
    mean_[i].store(s.mean(d), std::memory_order_relaxed);
    scale_[i].store(s.scale(d), std::memory_order_relaxed);
  }
  count_.store(s.count(), std::memory_order_relaxed);
  seq_.store(q + 2, std::memory_order_release);
}

void PublishedStatistics::read(StatisticsSnapshot& out) const {
  for (;;) {
    const std::uint64_t q1 = seq_.load(std::memory_order_acquire);
    if (q1 & 1u) continue;
    for (int d = 0; d < dim_; ++d) {
      const auto i = static_cast<std::size_t>(d);
      out.mean[i] = mean_[i].load(std::memory_order_relaxed);
      out.scale[i] = scale_[i].load(std::memory_order_relaxed);
    }
    out.count = count_.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) == q1) return;
  }
}

}  // namespace ilogmr
