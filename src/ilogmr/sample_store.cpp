#include "ilogmr/sample_store.hpp"

#include <algorithm>

namespace ilogmr {

SampleStore::SampleStore(int stride, std::size_t capacity)
    : stride_(stride), capacity_(capacity), chunks_((capacity + kChunkRows - 1) / kChunkRows) {}

bool SampleStore::append_unpublished(const double* row_values) {
  if (written_ >= capacity_) return false;
  const std::size_t c = written_ >> kChunkShift;
  if (!chunks_[c]) chunks_[c].reset(new double[kChunkRows * static_cast<std::size_t>(stride_)]);
  double* dst = chunks_[c].get() + (written_ & (kChunkRows - 1)) * static_cast<std::size_t>(stride_);
  std::copy(row_values, row_values + stride_, dst);
  ++written_;
  return true;
}

}  // namespace ilogmr
