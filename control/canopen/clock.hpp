#pragma once

#include <chrono>

namespace krhr::canopen {

// The time source of the canopen layer (SDO timeouts, heartbeat supervision, the feedback
// deadline). Injected so that tests run on a manual clock; the station passes SteadyClock or
// the loop's own monotonic clock.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual std::chrono::nanoseconds now() const noexcept = 0;
};

class SteadyClock final : public Clock {
 public:
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::steady_clock::now().time_since_epoch());
  }
};

}  // namespace krhr::canopen
