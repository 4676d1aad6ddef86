#include "control/canopen/nmt.hpp"

#include "control/canopen/cob_id.hpp"

namespace krhr::canopen {

can::CanFrame make_nmt_frame(NmtCommand command, std::uint8_t node_id) noexcept {
  can::CanFrame f;
  f.id = kNmtId;
  f.dlc = 2;
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node_id;
  return f;
}

can::CanFrame make_heartbeat_frame(std::uint8_t node_id, NmtState state) noexcept {
  can::CanFrame f;
  f.id = kHeartbeatBase + node_id;
  f.dlc = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

NmtState nmt_state_from_byte(std::uint8_t byte) noexcept {
  switch (byte & 0x7Fu) {
    case 0x00:
      return NmtState::kBootUp;
    case 0x04:
      return NmtState::kStopped;
    case 0x05:
      return NmtState::kOperational;
    case 0x7F:
      return NmtState::kPreOperational;
    default:
      return NmtState::kUnknown;
  }
}

std::string_view to_string(NmtState state) noexcept {
  switch (state) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
    case NmtState::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::string_view to_string(NmtCommand command) noexcept {
  switch (command) {
    case NmtCommand::kStart:
      return "start";
    case NmtCommand::kStop:
      return "stop";
    case NmtCommand::kEnterPreOperational:
      return "enter pre-operational";
    case NmtCommand::kResetNode:
      return "reset node";
    case NmtCommand::kResetCommunication:
      return "reset communication";
  }
  return "unknown";
}

}  // namespace krhr::canopen
