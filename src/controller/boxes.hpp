// Non-blocking exchange between the controller's threads: a single-slot seqlock box (latest
// value wins) and a bounded single-producer single-consumer ring (every value kept, in order).
// Neither allocates after construction, neither takes a lock, neither makes a syscall.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace ilogmr::controller {

//! Latest-value box for one writer thread and one reader thread. The payload is stored as
//! relaxed atomic words guarded by a sequence counter (a seqlock), so a torn read is detected
//! and retried, and no access is a data race. write() is wait-free; read() retries a bounded
//! number of times while a write is in progress and then reports failure (keep the old value).
template <class T>
class SeqlockBox {
  static_assert(std::is_trivially_copyable_v<T>, "SeqlockBox needs a trivially copyable payload");

 public:
  static constexpr int kMaxReadAttempts = 64;  //!< [-] read() retries before giving up

  //! Publishes v. Writer thread only.
  void write(const T& v) {
    std::array<std::uint64_t, kWords> buf{};
    std::memcpy(buf.data(), &v, sizeof(T));
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    // Release on every word: a reader that sees any new word also sees the odd sequence number.
    // (No standalone fences, which ThreadSanitizer cannot model; on x86 these are plain stores.)
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }

  //! Copies the latest value into out. False if nothing was written yet or every attempt
  //! overlapped a write (out untouched). `version` (optional) receives the number of writes
  //! the value reflects (1 for the first write). Reader thread only.
  bool read(T& out, std::uint64_t* version = nullptr) const {
    for (int attempt = 0; attempt < kMaxReadAttempts; ++attempt) {
      const std::uint64_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 == 0) return false;
      if ((s1 & 1U) != 0U) continue;
      std::array<std::uint64_t, kWords> buf;
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) != s1) continue;  // a write overlapped: retry
      std::memcpy(static_cast<void*>(&out), buf.data(), sizeof(T));
      if (version != nullptr) *version = s1 / 2;
      return true;
    }
    return false;
  }

  //! Number of completed writes (any thread).
  std::uint64_t version() const { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  alignas(64) std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

//! Bounded FIFO for exactly one producer thread and one consumer thread. push() fails when
//! full and pop() when empty; neither blocks. Capacity must be a power of two.
template <class T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "Capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing needs a trivially copyable payload");

 public:
  //! Appends v; false if the ring is full (v not stored). Producer thread only.
  bool push(const T& v) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == Capacity) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == Capacity) return false;
    }
    slots_[head & (Capacity - 1)] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  //! Removes the oldest value into out; false if empty. Consumer thread only.
  bool pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  //! Values currently queued (approximate when called concurrently; any thread).
  std::size_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  //! Maximum number of queued values.
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  alignas(64) std::atomic<std::size_t> head_{0};  // next slot to write (producer)
  std::size_t tail_cache_ = 0;                    // producer's view of tail_
  alignas(64) std::atomic<std::size_t> tail_{0};  // next slot to read (consumer)
  std::size_t head_cache_ = 0;                    // consumer's view of head_
  alignas(64) std::array<T, Capacity> slots_{};
};

}  // namespace ilogmr::controller
