// The counting allocator of alloc_counter.hpp (OBJECT library ilogmr::counting_malloc): linked
// into an executable, it reports every heap allocation of the process to the counter.
//
// Under a sanitizer, the sanitizer owns malloc (a replacement here would bypass it): count
// through its allocation hook instead. Otherwise replace the malloc family and forward to glibc;
// operator new, Eigen's aligned_malloc and C code all end up here.
#include <cerrno>
#include <cstddef>

#include "controller/alloc_counter.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ILOGMR_ALLOC_COUNT_HOOK 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define ILOGMR_ALLOC_COUNT_HOOK 1
#endif
#endif

namespace {
using ilogmr::controller::alloc::detail::note_allocation;
}  // namespace

#ifdef ILOGMR_ALLOC_COUNT_HOOK
// The sanitizer runtimes' (ASan, TSan; gcc and clang) public hook; declared here because
// gcc does not ship <sanitizer/allocator_interface.h>.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) { note_allocation(); }
void on_free(const volatile void*) {}
struct InstallHooks {
  InstallHooks() {
    if (__sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0)
      ilogmr::controller::alloc::detail::set_counting();
  }
} install_hooks;
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
struct MarkCounting {
  MarkCounting() { ilogmr::controller::alloc::detail::set_counting(); }
} mark_counting;
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note_allocation();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note_allocation();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note_allocation();
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif  // ILOGMR_ALLOC_COUNT_HOOK
