// Which demonstration each stored sample belongs to, and each demonstration's last sample as a
// reader sees it: the goal-consistency factor of the framing weights (src/ilogmr/README.md#goal-consistency).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace ilogmr {

//! One writer appends a demonstration id per stored row (in row order, before the row is
//! published); any reader asks, for a row below a size it observed, the newest row of the same
//! demonstration below that size. Chunked like SampleStore: nothing moves, the reader never
//! allocates or waits.
class DemoIndex {
 public:
  explicit DemoIndex(std::size_t capacity);

  //! Writer: row `written` (the store's next row) belongs to demonstration `id`. May allocate.
  void append(std::size_t row, std::int64_t id);
  //! Reader: the demonstration slot of a row (slots number the ids in order of first appearance).
  std::uint32_t slot(std::size_t row) const { return link(row).slot; }
  //! Reader: the newest row of `row`'s demonstration below `visible` (row < visible).
  std::size_t last_row(std::size_t row, std::size_t visible) const;

 private:
  static constexpr int kShift = 12;
  static constexpr std::size_t kRows = std::size_t{1} << kShift;
  static constexpr std::uint32_t kNone = 0xffffffffu;
  struct Link {
    std::uint32_t slot;  // the row's demonstration
    std::uint32_t prev;  // the demonstration's newest row before this one (kNone: the first)
  };
  const Link& link(std::size_t row) const { return links_[row >> kShift][row & (kRows - 1)]; }
  std::atomic<std::uint32_t>& newest(std::uint32_t slot) const { return newest_[slot >> kShift][slot & (kRows - 1)]; }

  std::vector<std::unique_ptr<Link[]>> links_;                         // per row, chunked
  std::vector<std::unique_ptr<std::atomic<std::uint32_t>[]>> newest_;  // per slot: its newest row, chunked
  std::unordered_map<std::int64_t, std::uint32_t> slot_of_;            // writer only
};

}  // namespace ilogmr
