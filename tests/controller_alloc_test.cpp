// The allocation counter (src/controller/alloc_counter.hpp, with its counting allocator): it counts
// allocations inside a tick scope, on that thread only, and nothing outside.
#include "controller/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace alloc = ilogmr::controller::alloc;

TEST(AllocCounter, CountsOnlyInsideTheTickScope) {
  const auto before = alloc::tick_allocations();
  const auto total_before = alloc::total_allocations();
  auto outside = std::make_unique<std::vector<int>>(100);  // not in a tick
  EXPECT_EQ(alloc::tick_allocations(), before);
  EXPECT_GT(alloc::total_allocations(), total_before) << "the replacement operator new is linked";
  {
    alloc::TickScope scope;
    EXPECT_TRUE(alloc::in_tick());
    std::vector<double> inside(1000);  // one allocation
    inside[10] = 1.0;
    EXPECT_EQ(alloc::tick_allocations(), before + 1);
    alloc::debug_allocate(64);
    EXPECT_EQ(alloc::tick_allocations(), before + 2);
    auto aligned = std::make_unique<std::aligned_storage_t<256, 128>>();  // aligned operator new
    (void)aligned;
    EXPECT_EQ(alloc::tick_allocations(), before + 3);
  }
  EXPECT_FALSE(alloc::in_tick());
  std::string big(1000, 'x');  // outside again
  EXPECT_EQ(alloc::tick_allocations(), before + 3);
}

TEST(AllocCounter, OtherThreadsAreNotCounted) {
  std::atomic<int> phase{0};    // 1: this thread is in a tick, 2: the other thread has allocated
  std::thread other([&phase] {  // started outside the tick (starting a thread allocates)
    while (phase.load() == 0) std::this_thread::yield();
    std::vector<int> v(1000);  // ... another thread allocating is not counted
    v[1] = 2;
    phase.store(2);
  });
  const auto before = alloc::tick_allocations();
  {
    alloc::TickScope scope;  // this thread is in a tick...
    phase.store(1);
    while (phase.load() != 2) std::this_thread::yield();
  }
  EXPECT_EQ(alloc::tick_allocations() - before, 0);
  other.join();
}

TEST(AllocCounter, GuardFiresForANewExpressionTheCompilerCouldElide) {
  const auto before = alloc::tick_allocations();
  {
    alloc::TickScope scope;
    alloc::debug_allocate(1);
  }
  EXPECT_EQ(alloc::tick_allocations() - before, 1);
}

}  // namespace
