// AllocGuard over the malloc-family replacement shared with ilogmr-bench (src/bench/alloc_count.cpp).
#include "alloc_guard.hpp"

#include "alloc_count.hpp"

namespace ilogmr::test {
AllocGuard::AllocGuard() { bench::alloc_count_enable(true); }
AllocGuard::~AllocGuard() { bench::alloc_count_enable(false); }
std::size_t AllocGuard::count() const { return bench::alloc_count(); }
}  // namespace ilogmr::test
