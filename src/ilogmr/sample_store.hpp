// Append-only sample store in fixed-size chunks: rows never move, so a reader can use every
// row below a published size while the writer appends.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

namespace ilogmr {

//! Rows of `stride` doubles (x then y). One writer appends; any thread reads rows below size().
class SampleStore {
 public:
  static constexpr int kChunkShift = 12;  //!< 4096 rows per chunk
  static constexpr std::size_t kChunkRows = std::size_t{1} << kChunkShift;

  //! Preallocates the chunk table for `capacity` rows (chunks themselves on demand).
  SampleStore(int stride, std::size_t capacity);

  int stride() const { return stride_; }              //!< [-] doubles per row
  std::size_t capacity() const { return capacity_; }  //!< [-] rows
  //! Rows published (acquire): rows below it are complete and immutable.
  std::size_t size() const { return size_.load(std::memory_order_acquire); }

  //! Writer: copies one row in (stride values) without publishing it; false when full.
  //! May allocate a chunk.
  bool append_unpublished(const double* row);
  //! Writer: makes every appended row visible (release).
  void publish() { size_.store(written_, std::memory_order_release); }
  std::size_t written() const { return written_; }  //!< writer: rows appended

  //! Row i (i < a size observed by the caller). Never allocates.
  const double* row(std::size_t i) const {
    return chunks_[i >> kChunkShift].get() + (i & (kChunkRows - 1)) * static_cast<std::size_t>(stride_);
  }

 private:
  int stride_;
  std::size_t capacity_;
  std::vector<std::unique_ptr<double[]>> chunks_;  // sized once; entries filled by the writer
  std::size_t written_ = 0;
  std::atomic<std::size_t> size_{0};
};

}  // namespace ilogmr
