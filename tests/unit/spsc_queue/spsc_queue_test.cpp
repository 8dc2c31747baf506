// SPDX-License-Identifier: MIT
// SpscQueue: FIFO order, a full queue refuses (nothing overwritten), no allocation, and a
// producer and a consumer on two threads passing a million elements, every one exactly
// once and in order (under ThreadSanitizer in CI).
#include <boost/test/unit_test.hpp>

#include <kiip/runtime/spsc_queue.hpp>

#include <array>
#include <cstdint>
#include <thread>

#include "allocation_counter.hpp"

namespace {
struct Block {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 32> copies{};
};
}  // namespace

BOOST_AUTO_TEST_CASE(elements_come_out_in_order_and_a_full_queue_refuses) {
  kiip::SpscQueue<int, 4> q;
  const kiip::test::AllocationCounter counter;
  BOOST_TEST(q.front() == nullptr);
  for (int k = 0; k < 4; ++k) {
    int* slot = q.tryPush();
    BOOST_REQUIRE(slot != nullptr);
    *slot = k;
    q.push();
  }
  BOOST_TEST(q.tryPush() == nullptr);  // full: the oldest is not overwritten
  BOOST_TEST(q.size() == 4u);
  for (int k = 0; k < 4; ++k) {
    int* e = q.front();
    BOOST_REQUIRE(e != nullptr);
    BOOST_TEST(*e == k);
    q.pop();
  }
  BOOST_TEST(q.front() == nullptr);
  if (kiip::test::allocationsCounted) BOOST_TEST(counter.count() == 0);
}

BOOST_AUTO_TEST_CASE(two_threads_pass_every_element_once_in_order) {
  static kiip::SpscQueue<Block, 64> q;
  constexpr std::uint64_t count = 1'000'000;
  std::thread producer([] {
    for (std::uint64_t k = 1; k <= count;) {
      Block* b = q.tryPush();
      if (b == nullptr) {
        std::this_thread::yield();
        continue;
      }
      b->sequence = k;
      b->copies.fill(k);
      q.push();
      ++k;
    }
  });
  std::uint64_t expected = 1, torn = 0;
  while (expected <= count) {
    Block* b = q.front();
    if (b == nullptr) {
      std::this_thread::yield();
      continue;
    }
    if (b->sequence != expected) break;
    for (std::uint64_t c : b->copies) torn += c != expected ? 1 : 0;
    q.pop();
    ++expected;
  }
  producer.join();
  BOOST_TEST(expected == count + 1);
  BOOST_TEST(torn == 0u);
}
