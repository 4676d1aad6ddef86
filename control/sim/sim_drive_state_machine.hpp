#pragma once

#include <cstdint>

namespace krhr::sim {

enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
};

// Device control commands (CiA 402 controlword bits 0..3 with bit 7 clear).
enum class Cia402Command : std::uint8_t {
  kNone,
  kDisableVoltage,   // xxxx xx0x
  kQuickStop,        // xxxx x01x
  kShutdown,         // xxxx x110
  kSwitchOn,         // xxxx 0111 (also "disable operation")
  kEnableOperation,  // xxxx 1111
};
[[nodiscard]] Cia402Command decode_controlword(std::uint16_t controlword) noexcept;

// Statusword bits 0..6 for a state: the CiA 402 patterns (ready to switch on, switched on,
// operation enabled, fault, voltage enabled, quick stop, switch on disabled). Bit 4 (voltage
// enabled) is set while the power stage is on: operation enabled, quick stop active and fault
// reaction active, as on the EPOS4.
[[nodiscard]] std::uint16_t statusword_state_bits(Cia402State state) noexcept;

// The CiA 402 device control state machine. Transitions are numbered as in CiA 402 (0 for
// none). Commands are decoded from controlword bits 0..3 while bit 7 is 0; while bit 7 is 1
// only its rising edge (fault reset) counts. From ready to switch on, "enable operation"
// (0x0F) performs transitions 3 and 4 at once; the number returned is 4.
class Cia402StateMachine {
 public:
  // Where the drive stands after power-up or NMT reset node (transition 0, then 1 when
  // initialisation completes).
  void power_up() noexcept;
  std::uint8_t initialisation_done() noexcept;

  // Applies a controlword. `quick_stop_option` is 0x605A; `fault_cause_present` refuses a
  // fault reset while the fault's cause persists.
  std::uint8_t apply_controlword(std::uint16_t controlword, std::int16_t quick_stop_option,
                                 bool fault_cause_present) noexcept;

  // A command the drive gives itself (a communication-loss reaction per 0x6007); it leaves
  // the fault-reset edge detection alone.
  std::uint8_t apply_local(Cia402Command command, std::int16_t quick_stop_option) noexcept;

  // A fault: transition 13 from any state but fault (no change when already faulted).
  std::uint8_t fault() noexcept;
  // Fault reaction finished: transition 14.
  std::uint8_t fault_reaction_done() noexcept;
  // A ramped quick stop (options 1..4) has stopped the motor: transition 12.
  std::uint8_t quick_stop_done() noexcept;

  [[nodiscard]] Cia402State state() const noexcept { return state_; }

 private:
  std::uint8_t apply(Cia402Command command, std::int16_t quick_stop_option) noexcept;

  Cia402State state_ = Cia402State::kNotReadyToSwitchOn;
  std::uint16_t last_controlword_ = 0;
};

}  // namespace krhr::sim
