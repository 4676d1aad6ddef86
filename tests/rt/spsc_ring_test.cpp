#include "control/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace {

TEST(SpscRing, HoldsExactlyItsCapacityAndCountsWhatItRefuses) {
  krhr::rt::SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i)
    EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  EXPECT_FALSE(ring.push(100));
  EXPECT_EQ(ring.size(), 4u);
  EXPECT_EQ(ring.dropped(), 2u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.pop(v));
}

TEST(SpscRing, DeliversEveryItemInOrderAcrossThreads) {
  krhr::rt::SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t kItems = 300000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (ring.push(i)) ++i;
    }
  });
  std::uint64_t expected = 0, v = 0;
  bool in_order = true;
  while (expected < kItems) {
    if (ring.pop(v)) {
      in_order = in_order && v == expected;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
}

}  // namespace
