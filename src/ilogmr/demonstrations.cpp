#include "ilogmr/demonstrations.hpp"

namespace ilogmr {

DemoIndex::DemoIndex(std::size_t capacity)
    : links_((capacity + kRows - 1) / kRows), newest_((capacity + kRows - 1) / kRows) {}

void DemoIndex::append(std::size_t row, std::int64_t id) {
  const auto found = slot_of_.find(id);
  const auto s = found != slot_of_.end() ? found->second : static_cast<std::uint32_t>(slot_of_.size());
  if (found == slot_of_.end()) {
    slot_of_.emplace(id, s);
    if (!newest_[s >> kShift]) {
      newest_[s >> kShift].reset(new std::atomic<std::uint32_t>[kRows]);
      for (std::size_t i = 0; i < kRows; ++i) newest_[s >> kShift][i].store(kNone, std::memory_order_relaxed);
    }
  }
  if (!links_[row >> kShift]) links_[row >> kShift].reset(new Link[kRows]);
  links_[row >> kShift][row & (kRows - 1)] = Link{s, newest(s).load(std::memory_order_relaxed)};
  // Release: a reader that sees this row as the newest also sees its link.
  newest(s).store(static_cast<std::uint32_t>(row), std::memory_order_release);
}

std::size_t DemoIndex::last_row(std::size_t row, std::size_t visible) const {
  std::uint32_t r = newest(link(row).slot).load(std::memory_order_acquire);
  while (r >= visible) r = link(r).prev;  // rows the caller cannot see yet: step back (row itself is visible)
  return r;
}

}  // namespace ilogmr
