#pragma once

#include <cstdint>

namespace krhr::test {

// Counts heap allocations made by the calling thread while it is alive. Linking
// krhr_alloc_counter replaces the global operator new/delete with counting versions, so
// this sees every `new`, including those of the standard library and Eigen. Under
// ThreadSanitizer (whose runtime owns operator new) it counts through the sanitizer allocator's
// malloc hook instead, which sees malloc too.
//
//   AllocationCounter counter;
//   run_cycles();
//   EXPECT_EQ(counter.allocations(), 0u);
class AllocationCounter {
 public:
  AllocationCounter();
  [[nodiscard]] std::uint64_t allocations() const;

 private:
  std::uint64_t start_;
};

// Total allocations by the calling thread since it started (for tests that need raw numbers).
std::uint64_t thread_allocation_count();

}  // namespace krhr::test
