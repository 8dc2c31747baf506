// SPDX-License-Identifier: MIT
// TripleBuffer<T>: the lock-free latest-value exchange between the solver thread (writer)
// and the host's getters (reader), docs/realtime.md. Neither side ever waits, and reading
// clears the "new" flag: the original's hasNew…() contract.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <new>
#include <type_traits>

namespace kiip {

/// Single writer, single reader, latest value wins.
///
/// Three slots: the writer owns one (the back), the reader owns one (the front), and the
/// third (the middle) holds the latest published value. publish() swaps back and middle,
/// read() swaps middle and front when something new is there; each swap is one atomic
/// exchange (acquire-release), so a read always returns a value that was completely
/// written and never one older than the previous read. No locks, no allocation after
/// construction, no system calls; T is copied only by write(const T&) and read(T&).
///
/// Class invariant: back_, front_ and the index in state_ are a permutation of {0, 1, 2};
/// only the writer touches slots_[back_], only the reader touches slots_[front_].
///
/// Threads: the writer functions (write, writeBuffer, publish) from one thread at a time,
/// the reader functions (hasNew, read, current) from one thread at a time; the two may be
/// different threads, or the same.
///
/// \tparam T a default-constructible, copy-assignable value (a pose struct of a few KB)
///
/// **Example**
/// \code
///   kiip::TripleBuffer<ActorPose> poses;
///   // solver thread, every frame:
///   ActorPose& next = poses.writeBuffer();  fillPose(next);  poses.publish();
///   // host thread, whenever it likes:
///   if (poses.hasNew()) draw(poses.read());
/// \endcode
template <class T>
class TripleBuffer {
  static_assert(std::is_default_constructible_v<T> && std::is_copy_assignable_v<T>,
                "kiip: TripleBuffer<T> needs a default-constructible, copy-assignable T");

 public:
  /// Three value-initialised slots; nothing is new yet.
  TripleBuffer() = default;
  /// Three copies of `initial`, which read() returns until the first publish().
  explicit TripleBuffer(const T& initial) : slots_{Slot{initial}, Slot{initial}, Slot{initial}} {}

  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // ---- writer ----

  /// The slot to fill before publish(). Its content is unspecified (an older value, not
  /// necessarily the last one published): overwrite every field.
  [[nodiscard]] T& writeBuffer() noexcept { return slots_[back_].value; }

  /// Makes the write buffer the latest value and sets the new flag. Never blocks.
  void publish() noexcept {
    const std::uint8_t old = state_.exchange(static_cast<std::uint8_t>(back_ | new_bit),
                                             std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & index_mask);
  }

  /// Copies `value` into the write buffer and publishes it.
  void write(const T& value) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    writeBuffer() = value;
    publish();
  }

  // ---- reader ----

  /// True if a value was published since the last read().
  [[nodiscard]] bool hasNew() const noexcept {
    return (state_.load(std::memory_order_acquire) & new_bit) != 0;
  }

  /// The latest published value (or the initial one), clearing the new flag. The
  /// reference stays valid and unchanged until this reader's next read().
  [[nodiscard]] const T& read() noexcept {
    takeNew();
    return slots_[front_].value;
  }

  /// If a new value was published, copies it into `out`, clears the new flag and returns
  /// true; otherwise returns false and leaves `out` alone.
  bool read(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    if (!takeNew()) return false;
    out = slots_[front_].value;
    return true;
  }

  /// The value the last read() returned (or the initial one), without looking for a new one.
  [[nodiscard]] const T& current() const noexcept { return slots_[front_].value; }

 private:
  static constexpr std::uint8_t index_mask = 0x3;
  static constexpr std::uint8_t new_bit = 0x4;
  static constexpr std::size_t line = 64;  // cache line: keep writer, reader and state apart

  bool takeNew() noexcept {
    if (!hasNew()) return false;
    const std::uint8_t old = state_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(old & index_mask);
    return true;
  }

  struct alignas(line) Slot {
    T value{};
  };

  std::array<Slot, 3> slots_{};
  alignas(line) std::atomic<std::uint8_t> state_{1};  // middle index | new_bit
  alignas(line) std::uint8_t back_ = 0;               // writer's slot
  alignas(line) std::uint8_t front_ = 2;              // reader's slot
};

}  // namespace kiip
