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
  //! `framings` > 0 keeps, per row, one approach start per framing (set_approach_start).
  explicit DemoIndex(std::size_t capacity, int framings = 0);

  //! Writer: row `written` (the store's next row) belongs to demonstration `id`. May allocate.
  void append(std::size_t row, std::int64_t id);
  //! Reader: the demonstration slot of a row (slots number the ids in order of first appearance).
  std::uint32_t slot(std::size_t row) const { return link(row).slot; }
  //! Reader: the newest row of `row`'s demonstration below `visible` (row < visible).
  std::size_t last_row(std::size_t row, std::size_t visible) const;
  //! Writer or reader: the row before `row` in its demonstration, or kNone (the first).
  std::uint32_t previous(std::size_t row) const { return link(row).prev; }
  //! Writer, before the row is published: with `row` as its demonstration's goal, the row of that
  //! demonstration from which, in framing f, the rest of it is its final approach (its farthest row
  //! from the goal). Reader: approach_start(goal_row, f), immutable once the row is visible.
  void set_approach_start(std::size_t row, int f, std::uint32_t start);
  std::uint32_t approach_start(std::size_t row, int f) const {
    return approach_[row >> kShift][(row & (kRows - 1)) * framings_ + static_cast<std::size_t>(f)];
  }
  static constexpr std::uint32_t kNone = 0xffffffffu;

 private:
  static constexpr int kShift = 12;
  static constexpr std::size_t kRows = std::size_t{1} << kShift;
  struct Link {
    std::uint32_t slot;  // the row's demonstration
    std::uint32_t prev;  // the demonstration's newest row before this one (kNone: the first)
  };
  const Link& link(std::size_t row) const { return links_[row >> kShift][row & (kRows - 1)]; }
  std::atomic<std::uint32_t>& newest(std::uint32_t slot) const { return newest_[slot >> kShift][slot & (kRows - 1)]; }

  std::vector<std::unique_ptr<Link[]>> links_;                         // per row, chunked
  std::vector<std::unique_ptr<std::atomic<std::uint32_t>[]>> newest_;  // per slot: its newest row, chunked
  std::vector<std::unique_ptr<std::uint32_t[]>> approach_;             // per row and framing, chunked
  std::size_t framings_;
  std::unordered_map<std::int64_t, std::uint32_t> slot_of_;  // writer only
};

}  // namespace ilogmr
