#pragma once

#include <chrono>
#include <cstdint>

#include "control/can/can_frame.hpp"

namespace krhr::sim {

// Heartbeat producer (object 0x1017, ms; 0 disables) on simulated time.
class HeartbeatProducer {
 public:
  // Sets the period and restarts the phase: the first heartbeat is one period later.
  void configure(std::uint16_t period_ms) noexcept;
  // Returns how many heartbeats fell due during dt.
  [[nodiscard]] int advance(std::chrono::nanoseconds dt) noexcept;

 private:
  std::chrono::nanoseconds period_{0};
  std::chrono::nanoseconds since_last_{0};
};

// Heartbeat consumer for one producer (object 0x1016 sub 1: node id in bits 16..23, time in ms
// in bits 0..15; either 0 disables). Monitoring starts with the first heartbeat received, as
// CiA 301 specifies, and stops after a loss until the next heartbeat re-arms it.
class HeartbeatConsumer {
 public:
  void configure(std::uint32_t entry) noexcept;
  // Returns true when `frame` is the watched producer's heartbeat (and re-arms the monitor).
  bool on_frame(const can::CanFrame& frame) noexcept;
  // Returns true once when the time since the last heartbeat exceeds the consumer time.
  [[nodiscard]] bool advance(std::chrono::nanoseconds dt) noexcept;
  [[nodiscard]] bool enabled() const noexcept { return timeout_.count() > 0; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }

 private:
  std::uint32_t cob_id_ = 0;
  std::chrono::nanoseconds timeout_{0};
  std::chrono::nanoseconds since_last_{0};
  bool armed_ = false;
};

}  // namespace krhr::sim
