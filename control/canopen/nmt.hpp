#pragma once

#include <cstdint>
#include <string_view>

#include "control/can/can_frame.hpp"

namespace krhr::canopen {

// CiA 301 network management: the commands the master sends (COB-ID 0x000, 2 bytes) and the
// node states a heartbeat or boot-up frame (0x700 + id, 1 byte) reports.
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
  kUnknown = 0xFF,  // not heard yet, or a byte that is no NMT state
};

inline constexpr std::uint8_t kNmtAllNodes = 0;

// node_id 0 addresses every node.
[[nodiscard]] can::CanFrame make_nmt_frame(NmtCommand command, std::uint8_t node_id) noexcept;

// Heartbeat/boot-up frame of `node_id` reporting `state` (the host's own heartbeat too).
[[nodiscard]] can::CanFrame make_heartbeat_frame(std::uint8_t node_id, NmtState state) noexcept;

// State from the first data byte of a heartbeat (bit 7, the node-guarding toggle, ignored).
[[nodiscard]] NmtState nmt_state_from_byte(std::uint8_t byte) noexcept;

[[nodiscard]] std::string_view to_string(NmtState state) noexcept;
[[nodiscard]] std::string_view to_string(NmtCommand command) noexcept;

}  // namespace krhr::canopen
