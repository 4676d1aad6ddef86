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

// SYNC with the counter (CiA 301: when the synchronous counter overflow value 0x1019 is 2..240
// the SYNC carries one byte, counting 1, 2, ..., overflow, 1, ...). `counter` 0: no counter.
[[nodiscard]] constexpr can::CanFrame make_sync_frame(std::uint8_t counter) noexcept {
  can::CanFrame f = make_sync_frame();
  if (counter != 0) {
    f.dlc = 1;
    f.data[0] = counter;
  }
  return f;
}

// Sends SYNC on one bus and counts what happened (real-time safe).
class SyncProducer {
 public:
  [[nodiscard]] can::SendResult produce(can::CanBus& bus, std::uint8_t counter = 0) noexcept {
    const can::SendResult r = bus.send(make_sync_frame(counter));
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
