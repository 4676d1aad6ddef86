#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace krhr::canopen {

// Something the drive layer noticed during a cycle. Trivially copyable, text in static
// storage: made and stored in the cycle without allocating.
enum class DriveEventKind : std::uint8_t {
  kEmcy,           // code = CiA 301 error code, detail = error register; text = decoded
  kBootUp,         // the node (re)booted and lost its configuration
  kNmtState,       // code = new NmtState, detail = previous
  kHeartbeatLost,  // no heartbeat for heartbeat_loss_periods periods
  kHeartbeatRestored,
  kFeedbackLost,    // TPDO1 missing for more than max_missed_cycles cycles: drive fault
  kStatusLost,      // TPDO2 missing for more than tpdo2_every + max_missed_cycles cycles
  kStateChange,     // CiA 402 state: code = new Cia402State, detail = previous
  kBus,             // code = can::BusEventKind, detail = the bus's detail
  kSendFailed,      // code = can::SendResult, detail = COB-ID
  kMalformedFrame,  // code = COB-ID, detail = data length
};

[[nodiscard]] constexpr std::string_view to_string(DriveEventKind k) noexcept {
  switch (k) {
    case DriveEventKind::kEmcy:
      return "emcy";
    case DriveEventKind::kBootUp:
      return "boot_up";
    case DriveEventKind::kNmtState:
      return "nmt_state";
    case DriveEventKind::kHeartbeatLost:
      return "heartbeat_lost";
    case DriveEventKind::kHeartbeatRestored:
      return "heartbeat_restored";
    case DriveEventKind::kFeedbackLost:
      return "feedback_lost";
    case DriveEventKind::kStatusLost:
      return "status_lost";
    case DriveEventKind::kStateChange:
      return "state_change";
    case DriveEventKind::kBus:
      return "bus";
    case DriveEventKind::kSendFailed:
      return "send_failed";
    case DriveEventKind::kMalformedFrame:
      return "malformed_frame";
  }
  return "unknown";
}

struct DriveEvent {
  static constexpr std::int16_t kNoDrive = -1;
  DriveEventKind kind = DriveEventKind::kBus;
  std::uint8_t bus = 0;      // index of the bus in the configuration
  std::uint8_t node_id = 0;  // 0: the bus itself
  std::int16_t drive = kNoDrive;
  std::uint32_t code = 0;
  std::uint32_t detail = 0;
  std::uint64_t cycle = 0;
  std::string_view text;  // static storage
};

// Fixed-capacity list of this cycle's events; when full, further events are counted.
template <std::size_t Capacity>
class FixedEventList {
 public:
  void push(const DriveEvent& e) noexcept {
    if (size_ < Capacity) {
      items_[size_++] = e;
    } else {
      ++dropped_;
    }
  }
  void clear() noexcept { size_ = 0; }
  [[nodiscard]] std::span<const DriveEvent> items() const noexcept {
    return {items_.data(), size_};
  }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  // Total events lost for lack of room since construction.
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  std::array<DriveEvent, Capacity> items_{};
  std::size_t size_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace krhr::canopen
