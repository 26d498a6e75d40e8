#include "controller/alloc_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace ilogmr::controller::alloc {

namespace {

// initial-exec: a static TLS slot, so reading it inside operator new never allocates.
__attribute__((tls_model("initial-exec"))) thread_local bool t_in_tick = false;
std::atomic<std::int64_t> g_tick_allocations{0};
std::atomic<std::int64_t> g_total_allocations{0};
void* volatile g_sink = nullptr;

inline void count() {
  g_total_allocations.fetch_add(1, std::memory_order_relaxed);
  if (t_in_tick) g_tick_allocations.fetch_add(1, std::memory_order_relaxed);
}

void* allocate(std::size_t size) {
  count();
  if (size == 0) size = 1;
  void* p = std::malloc(size);
  return p;
}

void* allocate_aligned(std::size_t size, std::size_t alignment) {
  count();
  if (size == 0) size = 1;
  if (alignment < sizeof(void*)) alignment = sizeof(void*);
  void* p = nullptr;
  if (posix_memalign(&p, alignment, size) != 0) return nullptr;
  return p;
}

}  // namespace

void set_in_tick(bool value) { t_in_tick = value; }
bool in_tick() { return t_in_tick; }
std::int64_t tick_allocations() { return g_tick_allocations.load(std::memory_order_relaxed); }
std::int64_t total_allocations() { return g_total_allocations.load(std::memory_order_relaxed); }

void debug_allocate(std::size_t bytes) {
  void* p = ::operator new(bytes);
  g_sink = p;
  ::operator delete(g_sink);
  g_sink = nullptr;
}

}  // namespace ilogmr::controller::alloc

namespace ialloc = ilogmr::controller::alloc;

void* operator new(std::size_t size) {
  void* p = ialloc::allocate(size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size) {
  void* p = ialloc::allocate(size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return ialloc::allocate(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return ialloc::allocate(size); }
void* operator new(std::size_t size, std::align_val_t al) {
  void* p = ialloc::allocate_aligned(size, static_cast<std::size_t>(al));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t size, std::align_val_t al) {
  void* p = ialloc::allocate_aligned(size, static_cast<std::size_t>(al));
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new(std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  return ialloc::allocate_aligned(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  return ialloc::allocate_aligned(size, static_cast<std::size_t>(al));
}

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
