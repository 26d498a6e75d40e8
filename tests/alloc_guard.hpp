// Counts every heap allocation (malloc family, and so operator new) made by the current
// thread while a guard is alive: this test binary replaces glibc's malloc entry points.
#pragma once

#include <cstddef>

namespace ilogmr::test {

class AllocGuard {
 public:
  AllocGuard();
  ~AllocGuard();
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  std::size_t count() const;  //!< allocations by this thread since construction
};

}  // namespace ilogmr::test
