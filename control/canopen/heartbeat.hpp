#pragma once

#include <chrono>
#include <cstdint>

#include "control/can/can_frame.hpp"
#include "control/canopen/nmt.hpp"

namespace krhr::canopen {

// Watches one node's heartbeat (CiA 301 heartbeat consumer). Lost when no heartbeat arrived
// for more than `loss_periods` producer periods since the last one (or since arm()).
// Real-time safe: times are passed in, nothing allocates.
class HeartbeatConsumer {
 public:
  HeartbeatConsumer() = default;
  HeartbeatConsumer(std::chrono::nanoseconds period, int loss_periods) noexcept
      : timeout_(period * loss_periods) {}

  // Starts supervision (e.g. when the node was started): the first heartbeat is due from now.
  void arm(std::chrono::nanoseconds now) noexcept {
    armed_ = true;
    lost_ = false;
    last_ = now;
  }
  void disarm() noexcept { armed_ = false; }

  // A heartbeat or boot-up frame of this node arrived. Returns true when it ends a loss.
  bool on_heartbeat(NmtState state, std::chrono::nanoseconds now) noexcept {
    state_ = state;
    last_ = now;
    const bool was_lost = lost_;
    lost_ = false;
    return was_lost;
  }

  // Returns true exactly once when the loss is detected.
  [[nodiscard]] bool check(std::chrono::nanoseconds now) noexcept {
    if (!armed_ || lost_ || now - last_ <= timeout_) return false;
    lost_ = true;
    return true;
  }

  [[nodiscard]] bool lost() const noexcept { return lost_; }
  [[nodiscard]] NmtState state() const noexcept { return state_; }
  [[nodiscard]] std::chrono::nanoseconds last_seen() const noexcept { return last_; }
  [[nodiscard]] std::chrono::nanoseconds timeout() const noexcept { return timeout_; }

 private:
  std::chrono::nanoseconds timeout_{0};
  std::chrono::nanoseconds last_{0};
  NmtState state_ = NmtState::kUnknown;
  bool armed_ = false;
  bool lost_ = false;
};

// The host's own heartbeat (the drives consume it through 0x1016): one frame per period.
class HeartbeatProducer {
 public:
  HeartbeatProducer() = default;
  HeartbeatProducer(std::uint8_t node_id, std::chrono::nanoseconds period) noexcept
      : node_id_(node_id), period_(period) {}

  // True when a heartbeat is due at `now`; then schedules the next one a period later
  // (or a period after `now` when the caller fell behind).
  [[nodiscard]] bool due(std::chrono::nanoseconds now) noexcept {
    if (started_ && now < next_) return false;
    next_ = (started_ && now - next_ < period_) ? next_ + period_ : now + period_;
    started_ = true;
    return true;
  }
  [[nodiscard]] can::CanFrame frame() const noexcept {
    return make_heartbeat_frame(node_id_, NmtState::kOperational);
  }
  [[nodiscard]] std::uint8_t node_id() const noexcept { return node_id_; }
  [[nodiscard]] std::chrono::nanoseconds period() const noexcept { return period_; }

 private:
  std::uint8_t node_id_ = 0;
  std::chrono::nanoseconds period_{0};
  std::chrono::nanoseconds next_{0};
  bool started_ = false;
};

}  // namespace krhr::canopen
