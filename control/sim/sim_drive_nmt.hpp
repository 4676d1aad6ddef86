#pragma once

#include <cstdint>

#include "control/can/can_frame.hpp"

namespace krhr::sim {

// CiA 301 NMT slave states; the values are the heartbeat state bytes.
enum class NmtState : std::uint8_t {
  kInitialising = 0x00,  // boot-up message carries this value
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

inline constexpr std::uint32_t kNmtCobId = 0x000;

// Decodes an NMT frame (0x000, 2 bytes: command, node id or 0 for all). Returns false when it
// is malformed, not addressed to `node_id`, or carries an unknown command.
[[nodiscard]] constexpr bool decode_nmt(const can::CanFrame& frame, std::uint8_t node_id,
                                        NmtCommand& command) noexcept {
  if (frame.id != kNmtCobId || frame.rtr || frame.dlc != 2) return false;
  if (frame.data[1] != 0 && frame.data[1] != node_id) return false;
  switch (frame.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      command = static_cast<NmtCommand>(frame.data[0]);
      return true;
    default:
      return false;
  }
}

}  // namespace krhr::sim
