#pragma once

#include <cstdint>
#include <string_view>

#include "control/canopen/cia402_state.hpp"

namespace krhr::canopen {

// What the host wants a drive to be.
enum class DriveRequest : std::uint8_t {
  kDisabled,   // no torque: shutdown (ready to switch on)
  kEnabled,    // operation enabled: shutdown -> switch on -> enable operation
  kQuickStop,  // the drive's own quick stop (0x605A decides what follows)
};

[[nodiscard]] std::string_view to_string(DriveRequest r) noexcept;

// Host-side proxy of one CiA 402 drive. Each cycle it takes the latest statusword (from the
// PDO) and returns the controlword to send in the RPDO, stepping through the state machine
// towards the request one transition at a time. No SDO, no allocation: real-time safe.
//
// A fault (or fault reaction) drops the request to kDisabled, so motion never resumes by
// itself after a fault: the controller must ask for fault_reset() and then enable() again.
// The fault reset sends bit 7 low, then high (the rising edge the drive acts on), and holds it
// high until the drive has left the fault state (a repeated request makes a new edge).
class Cia402Drive {
 public:
  void enable() noexcept { request_ = DriveRequest::kEnabled; }
  void disable() noexcept { request_ = DriveRequest::kDisabled; }
  void quick_stop() noexcept { request_ = DriveRequest::kQuickStop; }
  void fault_reset() noexcept {
    fault_reset_pending_ = true;
    // A repeated request while bit 7 is still high needs one low cycle for a new edge.
    reset_needs_low_ = (last_controlword_ & controlword::kFaultReset) != 0;
  }

  // Decodes the statusword and returns this cycle's controlword.
  [[nodiscard]] std::uint16_t next_controlword(std::uint16_t statusword) noexcept;

  [[nodiscard]] Cia402State state() const noexcept { return state_; }
  [[nodiscard]] DriveRequest request() const noexcept { return request_; }
  [[nodiscard]] bool fault_reset_pending() const noexcept { return fault_reset_pending_; }
  [[nodiscard]] std::uint16_t last_controlword() const noexcept { return last_controlword_; }

 private:
  [[nodiscard]] std::uint16_t towards_request() const noexcept;

  DriveRequest request_ = DriveRequest::kDisabled;
  Cia402State state_ = Cia402State::kUnknown;
  std::uint16_t last_controlword_ = controlword::kDisableVoltage;
  bool fault_reset_pending_ = false;
  bool reset_needs_low_ = false;
};

}  // namespace krhr::canopen
