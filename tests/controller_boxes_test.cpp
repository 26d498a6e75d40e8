// Non-blocking boxes between the controller's threads (src/controller/boxes.hpp).
#include "controller/boxes.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace {

using ilogmr::controller::SeqlockBox;
using ilogmr::controller::SpscRing;

// 20 words that a writer always fills with one value: a torn read shows two values.
struct Payload {
  std::int64_t w[20];
};

TEST(SeqlockBox, EmptyUntilWrittenThenLatestWins) {
  SeqlockBox<Payload> box;
  Payload p{};
  EXPECT_FALSE(box.read(p));
  EXPECT_EQ(box.version(), 0u);
  for (std::int64_t i = 1; i <= 3; ++i) {
    Payload in{};
    for (auto& w : in.w) w = i;
    box.write(in);
  }
  std::uint64_t version = 0;
  ASSERT_TRUE(box.read(p, &version));
  EXPECT_EQ(version, 3u);
  EXPECT_EQ(box.version(), 3u);
  for (auto w : p.w) EXPECT_EQ(w, 3);
}

TEST(SeqlockBox, ConcurrentReaderNeverSeesATornValue) {
  SeqlockBox<Payload> box;
  std::atomic<bool> stop{false};
  std::atomic<std::int64_t> writes{0};
  std::thread writer([&] {
    for (std::int64_t i = 1; !stop; ++i) {
      Payload in{};
      for (auto& w : in.w) w = i;
      box.write(in);
      writes = i;
    }
  });
  std::int64_t reads = 0, torn = 0, last = 0, backwards = 0, changes = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);  // a ceiling
  while ((reads < 20000 || changes < 200) && std::chrono::steady_clock::now() < deadline) {
    Payload p{};
    std::uint64_t version = 0;
    if (!box.read(p, &version)) continue;
    ++reads;
    for (auto w : p.w) torn += (w != p.w[0]) ? 1 : 0;
    if (p.w[0] < last) ++backwards;
    if (p.w[0] != last) ++changes;
    last = p.w[0];
    EXPECT_EQ(static_cast<std::int64_t>(version), p.w[0]);  // the value matches its version
  }
  stop = true;
  writer.join();
  EXPECT_GE(reads, 20000);
  EXPECT_GE(changes, 200) << "reads overlapped many writes";
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
}

TEST(SpscRing, FifoFullAndEmpty) {
  SpscRing<int, 4> ring;
  int v = 0;
  EXPECT_FALSE(ring.pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99)) << "a full ring refuses, it never overwrites";
  EXPECT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.pop(v));
  // Wrap around many times.
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.push(i));
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
}

TEST(SpscRing, ConcurrentProducerConsumerKeepsOrderAndLosesNothing) {
  SpscRing<std::int64_t, 1024> ring;
  constexpr std::int64_t kN = 100000;
  std::thread producer([&] {
    for (std::int64_t i = 0; i < kN; ++i) {
      while (!ring.push(i)) std::this_thread::yield();
    }
  });
  std::int64_t expected = 0;
  std::int64_t v = 0;
  while (expected < kN) {
    if (ring.pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_FALSE(ring.pop(v));
}

}  // namespace
