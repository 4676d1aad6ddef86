#include "control/rt/control_loop.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "tests/support/alloc_counter.hpp"

namespace {

using krhr::rt::ControlLoop;
using krhr::rt::CycleInfo;
using krhr::rt::Nanos;
using krhr::rt::SteppedClock;

// Records deadlines; optionally burns simulated time in one cycle to provoke an overrun.
class RecordingTask final : public krhr::rt::CycleTask {
 public:
  explicit RecordingTask(SteppedClock& clock) : clock_(clock) { deadlines.reserve(64); }
  void cycle(const CycleInfo& info) noexcept override {
    if (deadlines.size() < deadlines.capacity()) deadlines.push_back(info.deadline);
    if (info.seq == slow_cycle) clock_.advance(slow_by);
    ++count;
  }
  SteppedClock& clock_;
  std::vector<Nanos> deadlines;
  std::uint64_t slow_cycle = ~0ULL;
  Nanos slow_by{0};
  std::uint64_t count = 0;
};

TEST(ControlLoop, RefusesRatesOutsideTheAllowedRange) {
  SteppedClock clock;
  RecordingTask task(clock);
  EXPECT_THROW(ControlLoop(100.0, clock, task), std::invalid_argument);
  EXPECT_THROW(ControlLoop(5000.0, clock, task), std::invalid_argument);
  EXPECT_NO_THROW(ControlLoop(250.0, clock, task));
  EXPECT_NO_THROW(ControlLoop(4000.0, clock, task));
}

TEST(ControlLoop, WakesOnAbsoluteDeadlinesOnePeriodApart) {
  SteppedClock clock;
  RecordingTask task(clock);
  ControlLoop loop(1000.0, clock, task);
  loop.run_cycles(10);
  ASSERT_EQ(task.deadlines.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(task.deadlines[i], Nanos(1'000'000 * static_cast<std::int64_t>(i + 1)));
  }
  EXPECT_EQ(loop.timing().overruns, 0u);
  EXPECT_EQ(loop.timing().cycles, 10u);
  EXPECT_DOUBLE_EQ(loop.timing().period.mean_us(), 1000.0);
}

TEST(ControlLoop, SkipsMissedPeriodsInsteadOfCatchingUp) {
  SteppedClock clock;
  RecordingTask task(clock);
  task.slow_cycle = 4;
  task.slow_by = Nanos(2'500'000);  // 2.5 periods of compute in cycle 4
  ControlLoop loop(1000.0, clock, task);
  loop.run_cycles(8);
  // Cycle 4 was due at 5 ms and ended at 7.5 ms: the 6 and 7 ms deadlines are skipped.
  EXPECT_EQ(loop.timing().overruns, 2u);
  EXPECT_EQ(task.deadlines[4], Nanos(5'000'000));
  EXPECT_EQ(task.deadlines[5], Nanos(8'000'000));
  EXPECT_EQ(task.deadlines[6], Nanos(9'000'000));
  EXPECT_DOUBLE_EQ(loop.timing().compute.max_us(), 2500.0);
}

TEST(ControlLoop, SteppedCyclesAllocateNothing) {
  SteppedClock clock;
  RecordingTask task(clock);
  ControlLoop loop(1000.0, clock, task);
  loop.run_cycles(100);  // warm-up
  krhr::test::AllocationCounter counter;
  loop.run_cycles(10'000);
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(task.count, 10'100u);
}

TEST(ControlLoop, RunsOnItsOwnThreadUntilStopped) {
  krhr::rt::MonotonicClock clock;
  SteppedClock unused;
  RecordingTask task(unused);
  ControlLoop loop(1000.0, clock, task);
  const auto result = loop.start(krhr::rt::RealtimeRequest{}, /*require_realtime=*/false);
  ASSERT_TRUE(result.started);
  while (task.count < 20)
    std::this_thread::yield();
  loop.request_stop();
  loop.join();
  EXPECT_GE(loop.timing().cycles, 20u);
  EXPECT_FALSE(loop.running());
}

}  // namespace
