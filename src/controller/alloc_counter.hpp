// Counting global operator new/delete for the controller binary (and its tests): every heap
// allocation made on a thread while that thread is inside a control tick is counted. This is
// how the daemon proves, in the daemon, that its tick never allocates.
//
// The replacement operators live in alloc_counter.cpp, which also defines the functions below,
// so any program that calls them links the replacement. They forward to malloc/free.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ilogmr::controller::alloc {

//! Marks the calling thread as inside (true) or outside (false) a tick. Never allocates.
void set_in_tick(bool in_tick);
//! True while the calling thread is inside a tick.
bool in_tick();
//! [-] allocations made inside ticks since start (any thread may read).
std::int64_t tick_allocations();
//! [-] allocations made by the whole process since start (any thread may read).
std::int64_t total_allocations();

//! RAII: marks the calling thread as inside a tick for the scope's lifetime.
class TickScope {
 public:
  TickScope() { set_in_tick(true); }
  ~TickScope() { set_in_tick(false); }
  TickScope(const TickScope&) = delete;
  TickScope& operator=(const TickScope&) = delete;
};

//! Allocates and frees one block through operator new (used by --debug-allocate-in-tick to
//! prove that the counter fires). The compiler cannot elide it.
void debug_allocate(std::size_t bytes);

}  // namespace ilogmr::controller::alloc
