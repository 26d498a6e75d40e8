// The heap-allocation counter of the programs that prove a path never allocates: the controller's
// tick (ilogmr-controller), Model::predict (ilogmr-bench, model_alloc_test), the allocation tests.
//
// Two parts:
//  - this interface (library ilogmr::alloc_counter, linked by the controller library): a thread
//    marks the region that must not allocate (a tick), and the counts below read the result;
//  - the counting allocator (OBJECT library ilogmr::counting_malloc, counting_malloc.cpp), linked
//    into executables only: it replaces the malloc family (so it sees operator new, Eigen's
//    aligned_malloc and C code alike), or under ASan/TSan installs the sanitizer's allocation hook.
// A program that does not link ilogmr::counting_malloc counts nothing: counting() is false and
// every count is -1.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ilogmr::controller::alloc {

//! True when this program links the counting allocator (ilogmr::counting_malloc).
bool counting();

//! Marks the calling thread as inside (true) or outside (false) a tick. Entering a tick resets the
//! thread's count (thread_tick_allocations). Never allocates.
void set_in_tick(bool in_tick);
//! True while the calling thread is inside a tick.
bool in_tick();

//! [-] allocations made inside ticks since start, by any thread (any thread may read); -1 if not counting.
std::int64_t tick_allocations();
//! [-] allocations made by the calling thread since it last entered a tick; -1 if not counting.
std::int64_t thread_tick_allocations();
//! [-] allocations made by the whole process since start; -1 if not counting.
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

namespace detail {
//! Called by the counting allocator for every allocation of the process. Never allocates.
void note_allocation();
//! Called once by the counting allocator when it is in place.
void set_counting();
}  // namespace detail

}  // namespace ilogmr::controller::alloc
