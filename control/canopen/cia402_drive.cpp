#include "control/canopen/cia402_drive.hpp"

namespace krhr::canopen {

std::string_view to_string(DriveRequest r) noexcept {
  switch (r) {
    case DriveRequest::kDisabled:
      return "disabled";
    case DriveRequest::kEnabled:
      return "enabled";
    case DriveRequest::kQuickStop:
      return "quick stop";
  }
  return "unknown";
}

std::uint16_t Cia402Drive::towards_request() const noexcept {
  using S = Cia402State;
  namespace cw = controlword;
  switch (request_) {
    case DriveRequest::kEnabled:
      switch (state_) {
        case S::kSwitchOnDisabled:
          return cw::kShutdown;
        case S::kReadyToSwitchOn:
          return cw::kSwitchOn;
        case S::kSwitchedOn:
        case S::kOperationEnabled:
          return cw::kEnableOperation;
        // Leave a quick stop through switch on disabled, then start the sequence anew.
        case S::kQuickStopActive:
          return cw::kDisableVoltage;
        default:
          return cw::kDisableVoltage;
      }
    case DriveRequest::kQuickStop:
      return cw::kQuickStop;
    case DriveRequest::kDisabled:
      return state_ == S::kQuickStopActive ? cw::kDisableVoltage : cw::kShutdown;
  }
  return cw::kDisableVoltage;
}

std::uint16_t Cia402Drive::next_controlword(std::uint16_t statusword) noexcept {
  state_ = decode_statusword(statusword);
  std::uint16_t cw = controlword::kDisableVoltage;
  const bool in_fault =
      state_ == Cia402State::kFault || state_ == Cia402State::kFaultReactionActive;
  if (in_fault) request_ = DriveRequest::kDisabled;

  if (state_ == Cia402State::kFault && fault_reset_pending_) {
    cw = reset_needs_low_ ? controlword::kDisableVoltage : controlword::kFaultReset;
    reset_needs_low_ = false;
  } else if (in_fault || state_ == Cia402State::kNotReadyToSwitchOn ||
             state_ == Cia402State::kUnknown) {
    cw = controlword::kDisableVoltage;
  } else {
    fault_reset_pending_ = false;
    cw = towards_request();
  }
  last_controlword_ = cw;
  return cw;
}

}  // namespace krhr::canopen
