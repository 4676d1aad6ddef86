#pragma once

#include <chrono>
#include <cstdint>

namespace krhr::rt {

using Nanos = std::chrono::nanoseconds;

// The loop's notion of time. The real clock sleeps on absolute deadlines; the stepped clock
// jumps to the deadline at once, so a test runs the very same loop faster than real time and
// deterministically.
class CycleClock {
 public:
  virtual ~CycleClock() = default;
  [[nodiscard]] virtual Nanos now() noexcept = 0;
  virtual void sleep_until(Nanos deadline) noexcept = 0;
};

// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME): no drift, EINTR-safe.
class MonotonicClock final : public CycleClock {
 public:
  [[nodiscard]] Nanos now() noexcept override;
  void sleep_until(Nanos deadline) noexcept override;
};

// Simulated time: starts at 0 and advances only by sleeping (or explicitly, to model
// compute time in tests).
class SteppedClock final : public CycleClock {
 public:
  [[nodiscard]] Nanos now() noexcept override { return now_; }
  void sleep_until(Nanos deadline) noexcept override {
    if (deadline > now_) now_ = deadline;
  }
  void advance(Nanos dt) noexcept { now_ += dt; }

 private:
  Nanos now_{0};
};

}  // namespace krhr::rt
