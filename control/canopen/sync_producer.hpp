#pragma once

#include <cstdint>

#include "control/can/can_bus.hpp"
#include "control/canopen/cob_id.hpp"

namespace krhr::canopen {

// SYNC without the optional counter byte: 0 data bytes, the cheapest frame on the bus.
[[nodiscard]] constexpr can::CanFrame make_sync_frame() noexcept {
  can::CanFrame f;
  f.id = kSyncId;
  f.dlc = 0;
  return f;
}

// Sends SYNC on one bus and counts what happened (real-time safe).
class SyncProducer {
 public:
  [[nodiscard]] can::SendResult produce(can::CanBus& bus) noexcept {
    const can::SendResult r = bus.send(make_sync_frame());
    if (r == can::SendResult::kOk) {
      ++sent_;
    } else {
      ++failed_;
    }
    return r;
  }
  [[nodiscard]] std::uint64_t sent() const noexcept { return sent_; }
  [[nodiscard]] std::uint64_t failed() const noexcept { return failed_; }

 private:
  std::uint64_t sent_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace krhr::canopen
