#include "control/sim/sim_drive_heartbeat.hpp"

namespace krhr::sim {

void HeartbeatProducer::configure(std::uint16_t period_ms) noexcept {
  period_ = std::chrono::milliseconds(period_ms);
  since_last_ = std::chrono::nanoseconds{0};
}

int HeartbeatProducer::advance(std::chrono::nanoseconds dt) noexcept {
  if (period_.count() <= 0) return 0;
  since_last_ += dt;
  int due = 0;
  while (since_last_ >= period_) {
    since_last_ -= period_;
    ++due;
  }
  return due;
}

void HeartbeatConsumer::configure(std::uint32_t entry) noexcept {
  const std::uint32_t node = (entry >> 16) & 0xFF;
  const std::uint32_t time_ms = entry & 0xFFFF;
  armed_ = false;
  since_last_ = std::chrono::nanoseconds{0};
  if (node == 0 || node > 127 || time_ms == 0) {
    timeout_ = std::chrono::nanoseconds{0};
    cob_id_ = 0;
    return;
  }
  timeout_ = std::chrono::milliseconds(time_ms);
  cob_id_ = 0x700 + node;
}

bool HeartbeatConsumer::on_frame(const can::CanFrame& frame) noexcept {
  if (!enabled() || frame.id != cob_id_ || frame.rtr || frame.dlc != 1) return false;
  armed_ = true;
  since_last_ = std::chrono::nanoseconds{0};
  return true;
}

bool HeartbeatConsumer::advance(std::chrono::nanoseconds dt) noexcept {
  if (!armed_) return false;
  since_last_ += dt;
  if (since_last_ <= timeout_) return false;
  armed_ = false;
  return true;
}

}  // namespace krhr::sim
