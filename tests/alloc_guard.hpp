// Counts every heap allocation (malloc family, and so operator new) made by the current thread
// while a guard is alive: the guard is a tick of the allocation counter
// (src/controller/alloc_counter.hpp); the test links its counting allocator, ilogmr::counting_malloc.
#pragma once

#include <cstddef>

#include "controller/alloc_counter.hpp"

namespace ilogmr::test {

class AllocGuard {
 public:
  AllocGuard() = default;
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  //! Allocations by this thread since construction (SIZE_MAX if the program does not count).
  std::size_t count() const { return static_cast<std::size_t>(controller::alloc::thread_tick_allocations()); }

 private:
  controller::alloc::TickScope tick_;
};

}  // namespace ilogmr::test
