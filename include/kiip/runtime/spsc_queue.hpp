// SPDX-License-Identifier: MIT
// SpscQueue<T, N>: a bounded lock-free queue between one producer and one consumer thread,
// for streams where every element counts (frames handed from a receiver to the solver, and
// from the solver to the publisher). Unlike TripleBuffer, nothing is overwritten: a full
// queue refuses the element and the producer decides (count a drop, skip).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <type_traits>

namespace kiip {

/// Single producer, single consumer, capacity N (a power of two). Elements live in the
/// queue: the producer fills the slot tryPush() hands out and commits it with push(); the
/// consumer reads front() and releases it with pop(). No allocation after construction, no
/// locks, no system calls; each side does one acquire load and one release store.
///
/// Threads: tryPush/push from one thread, front/pop from one thread (possibly another).
template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "kiip: SpscQueue capacity must be a power of two");
  static_assert(std::is_default_constructible_v<T>, "kiip: SpscQueue<T> needs a default-constructible T");

 public:
  SpscQueue() = default;
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  /// Every slot, for set-up (sizing vectors inside T before the stream starts).
  template <class F>
  void forEachSlot(F&& f) {
    for (T& slot : slots_) f(slot);
  }

  // ---- producer ----

  /// The slot to fill next, or nullptr when the queue is full. Its content is an older
  /// element's: overwrite what you use.
  [[nodiscard]] T* tryPush() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= N) return nullptr;
    return &slots_[tail & (N - 1)];
  }
  /// Makes the slot tryPush() returned visible to the consumer.
  void push() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  // ---- consumer ----

  /// The oldest element, or nullptr when empty. Valid until pop().
  [[nodiscard]] T* front() noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[head & (N - 1)];
  }
  /// Releases the element front() returned.
  void pop() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  /// Elements queued (approximate while the other side works).
  [[nodiscard]] std::size_t size() const noexcept {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() noexcept { return N; }

 private:
  static constexpr std::size_t line = 64;
  std::array<T, N> slots_{};
  alignas(line) std::atomic<std::size_t> head_{0};
  alignas(line) std::atomic<std::size_t> tail_{0};
};

}  // namespace kiip
