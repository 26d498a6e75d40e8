#include "controller/alloc_counter.hpp"

#include <atomic>
#include <new>

namespace ilogmr::controller::alloc {

namespace {

// initial-exec: static TLS slots, so reading them inside malloc never allocates.
__attribute__((tls_model("initial-exec"))) thread_local bool t_in_tick = false;
__attribute__((tls_model("initial-exec"))) thread_local std::int64_t t_tick_count = 0;
std::atomic<bool> g_counting{false};
std::atomic<std::int64_t> g_tick_allocations{0};
std::atomic<std::int64_t> g_total_allocations{0};
void* volatile g_sink = nullptr;

std::int64_t if_counting(std::int64_t value) { return counting() ? value : -1; }

}  // namespace

namespace detail {
void note_allocation() {
  g_total_allocations.fetch_add(1, std::memory_order_relaxed);
  if (!t_in_tick) return;
  ++t_tick_count;
  g_tick_allocations.fetch_add(1, std::memory_order_relaxed);
}
void set_counting() { g_counting.store(true, std::memory_order_release); }
}  // namespace detail

bool counting() { return g_counting.load(std::memory_order_acquire); }

void set_in_tick(bool value) {
  if (value) t_tick_count = 0;
  t_in_tick = value;
}
bool in_tick() { return t_in_tick; }

std::int64_t tick_allocations() { return if_counting(g_tick_allocations.load(std::memory_order_relaxed)); }
std::int64_t thread_tick_allocations() { return if_counting(t_tick_count); }
std::int64_t total_allocations() { return if_counting(g_total_allocations.load(std::memory_order_relaxed)); }

void debug_allocate(std::size_t bytes) {
  g_sink = ::operator new(bytes);
  ::operator delete(g_sink);
  g_sink = nullptr;
}

}  // namespace ilogmr::controller::alloc
