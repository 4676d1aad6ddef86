#include "control/sim/sim_drive_state_machine.hpp"

namespace krhr::sim {
namespace {

using Command = Cia402Command;
constexpr std::uint16_t kFaultResetBit = 0x0080;

// Options 5..8: the drive stays in quick stop active after stopping.
bool stays_in_quick_stop(std::int16_t option) noexcept {
  return option >= 5 && option <= 8;
}

}  // namespace

Cia402Command decode_controlword(std::uint16_t cw) noexcept {
  if ((cw & kFaultResetBit) != 0) return Command::kNone;
  if ((cw & 0x0002) == 0) return Command::kDisableVoltage;
  if ((cw & 0x0004) == 0) return Command::kQuickStop;
  if ((cw & 0x0001) == 0) return Command::kShutdown;
  return (cw & 0x0008) == 0 ? Command::kSwitchOn : Command::kEnableOperation;
}

std::uint16_t statusword_state_bits(Cia402State state) noexcept {
  switch (state) {
    case Cia402State::kNotReadyToSwitchOn:
      return 0x0000;
    case Cia402State::kSwitchOnDisabled:
      return 0x0040;
    case Cia402State::kReadyToSwitchOn:
      return 0x0021;
    case Cia402State::kSwitchedOn:
      return 0x0023;
    case Cia402State::kOperationEnabled:
      return 0x0037;
    case Cia402State::kQuickStopActive:
      return 0x0017;
    case Cia402State::kFaultReactionActive:
      return 0x001F;
    case Cia402State::kFault:
      return 0x0008;
  }
  return 0;
}

void Cia402StateMachine::power_up() noexcept {
  state_ = Cia402State::kNotReadyToSwitchOn;
  last_controlword_ = 0;
}

std::uint8_t Cia402StateMachine::initialisation_done() noexcept {
  if (state_ != Cia402State::kNotReadyToSwitchOn) return 0;
  state_ = Cia402State::kSwitchOnDisabled;
  return 1;
}

std::uint8_t Cia402StateMachine::apply_controlword(std::uint16_t cw, std::int16_t quick_stop_option,
                                                   bool fault_cause_present) noexcept {
  const bool reset_edge = (cw & kFaultResetBit) != 0 && (last_controlword_ & kFaultResetBit) == 0;
  last_controlword_ = cw;
  if (state_ == Cia402State::kFault) {
    if (reset_edge && !fault_cause_present) {
      state_ = Cia402State::kSwitchOnDisabled;
      return 15;
    }
    return 0;
  }
  return apply(decode_controlword(cw), quick_stop_option);
}

std::uint8_t Cia402StateMachine::apply_local(Cia402Command command,
                                             std::int16_t quick_stop_option) noexcept {
  return apply(command, quick_stop_option);
}

std::uint8_t Cia402StateMachine::apply(Cia402Command command,
                                       std::int16_t quick_stop_option) noexcept {
  switch (state_) {
    case Cia402State::kNotReadyToSwitchOn:
    case Cia402State::kFaultReactionActive:
    case Cia402State::kFault:
      return 0;
    case Cia402State::kSwitchOnDisabled:
      if (command == Command::kShutdown) {
        state_ = Cia402State::kReadyToSwitchOn;
        return 2;
      }
      return 0;
    case Cia402State::kReadyToSwitchOn:
      switch (command) {
        case Command::kSwitchOn:
          state_ = Cia402State::kSwitchedOn;
          return 3;
        case Command::kEnableOperation:
          state_ = Cia402State::kOperationEnabled;
          return 4;
        case Command::kDisableVoltage:
        case Command::kQuickStop:
          state_ = Cia402State::kSwitchOnDisabled;
          return 7;
        default:
          return 0;
      }
    case Cia402State::kSwitchedOn:
      switch (command) {
        case Command::kEnableOperation:
          state_ = Cia402State::kOperationEnabled;
          return 4;
        case Command::kShutdown:
          state_ = Cia402State::kReadyToSwitchOn;
          return 6;
        case Command::kDisableVoltage:
        case Command::kQuickStop:
          state_ = Cia402State::kSwitchOnDisabled;
          return 10;
        default:
          return 0;
      }
    case Cia402State::kOperationEnabled:
      switch (command) {
        case Command::kSwitchOn:
          state_ = Cia402State::kSwitchedOn;
          return 5;
        case Command::kShutdown:
          state_ = Cia402State::kReadyToSwitchOn;
          return 8;
        case Command::kDisableVoltage:
          state_ = Cia402State::kSwitchOnDisabled;
          return 9;
        case Command::kQuickStop:
          // Option 0 disables the drive function at once (11 and 12 together).
          state_ = quick_stop_option == 0 ? Cia402State::kSwitchOnDisabled
                                          : Cia402State::kQuickStopActive;
          return 11;
        default:
          return 0;
      }
    case Cia402State::kQuickStopActive:
      if (command == Command::kDisableVoltage) {
        state_ = Cia402State::kSwitchOnDisabled;
        return 12;
      }
      if (command == Command::kEnableOperation && stays_in_quick_stop(quick_stop_option)) {
        state_ = Cia402State::kOperationEnabled;
        return 16;
      }
      return 0;
  }
  return 0;
}

std::uint8_t Cia402StateMachine::fault() noexcept {
  if (state_ == Cia402State::kFault || state_ == Cia402State::kFaultReactionActive) return 0;
  state_ = Cia402State::kFaultReactionActive;
  return 13;
}

std::uint8_t Cia402StateMachine::fault_reaction_done() noexcept {
  if (state_ != Cia402State::kFaultReactionActive) return 0;
  state_ = Cia402State::kFault;
  return 14;
}

std::uint8_t Cia402StateMachine::quick_stop_done() noexcept {
  if (state_ != Cia402State::kQuickStopActive) return 0;
  state_ = Cia402State::kSwitchOnDisabled;
  return 12;
}

}  // namespace krhr::sim
