#include "tests/support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <vector>

namespace {

TEST(AllocationCounter, CountsEveryHeapAllocationOfThisThread) {
  krhr::test::AllocationCounter counter;
  auto v = std::make_unique<std::vector<int>>(100);
  EXPECT_EQ(counter.allocations(), 2u);
}

TEST(AllocationCounter, SeesNoAllocationWhenWorkStaysOnTheStack) {
  krhr::test::AllocationCounter counter;
  std::array<double, 64> a{};
  for (std::size_t i = 0; i < a.size(); ++i)
    a[i] = static_cast<double>(i) * 0.5;
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_DOUBLE_EQ(a[10], 5.0);
}

}  // namespace
