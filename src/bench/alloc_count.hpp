// Heap allocations made by the calling thread (this executable replaces the malloc family, or
// under ASan/TSan installs the sanitizer's allocation hook).
#pragma once

#include <cstddef>

namespace ilogmr::bench {
void alloc_count_enable(bool on);  //!< start/stop counting on this thread
std::size_t alloc_count();         //!< allocations counted on this thread
}  // namespace ilogmr::bench
