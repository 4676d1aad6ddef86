#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "control/can/can_frame.hpp"

namespace krhr::sim {

// Faults a test can switch on and off on a simulated drive (SimDrive::set_fault).
enum class InjectedFault : std::uint8_t {
  kOvercurrent,    // EMCY 0x2310, CiA 402 fault; the fault latches until reset after it is off
  kSilence,        // the node neither receives nor sends anything (a cut cable)
  kHeartbeatLoss,  // the node stops producing heartbeats; everything else works
  kStuckPosition,  // the encoder stops counting: position frozen, velocity 0; the counts
                   // missed while stuck are lost (a permanent offset), as on a real encoder
};
inline constexpr std::size_t kInjectedFaultCount = 4;

// CiA 301 / CiA 402 emergency error codes the drive sends.
namespace emcy_code {
inline constexpr std::uint16_t kNoError = 0x0000;  // error reset or no error
inline constexpr std::uint16_t kGeneric = 0x1000;
inline constexpr std::uint16_t kOvercurrent = 0x2310;
inline constexpr std::uint16_t kHeartbeat = 0x8130;  // life guard or heartbeat error
inline constexpr std::uint16_t kPdoLength = 0x8210;  // PDO not processed: length error
}  // namespace emcy_code

// Bits of the error register 0x1001.
namespace error_register {
inline constexpr std::uint8_t kGeneric = 0x01;
inline constexpr std::uint8_t kCurrent = 0x02;
inline constexpr std::uint8_t kVoltage = 0x04;
inline constexpr std::uint8_t kTemperature = 0x08;
inline constexpr std::uint8_t kCommunication = 0x10;
inline constexpr std::uint8_t kDeviceProfile = 0x20;
inline constexpr std::uint8_t kManufacturer = 0x80;
}  // namespace error_register

// One error as an EMCY frame carries it.
struct DriveError {
  std::uint16_t code = emcy_code::kGeneric;
  std::uint8_t register_bits = error_register::kGeneric;
  std::array<std::uint8_t, 5> manufacturer{};
  bool causes_fault = false;  // CiA 402 fault (latched) rather than a warning
};

// EMCY frame: error code (u16 LE), error register (u8), 5 manufacturer-specific bytes.
can::CanFrame make_emcy_frame(std::uint32_t cob_id, std::uint16_t code,
                              std::uint8_t error_register_value,
                              const std::array<std::uint8_t, 5>& manufacturer = {}) noexcept;

// Where an error comes from; each source holds at most one error at a time.
enum class ErrorSource : std::uint8_t { kOvercurrent, kGeneric, kHeartbeatConsumer, kPdo };
inline constexpr std::size_t kErrorSourceCount = 4;

// The drive's present errors, from which 0x1001 and 0x603F follow. A warning is active while
// its cause is present. A fault stays active after its cause has gone, until a fault reset
// (which is refused while any fault cause is still present).
class DriveErrors {
 public:
  // The cause is present. Returns true when the error became active (an EMCY is due).
  bool raise(ErrorSource source, const DriveError& error) noexcept;
  // The cause has gone. Returns true when the error became inactive (EMCY 0x0000 is due);
  // faults stay active until reset_faults().
  bool resolve(ErrorSource source) noexcept;
  [[nodiscard]] bool fault_cause_present() const noexcept;
  // Clears the faults whose cause has gone. Returns true when anything was cleared.
  bool reset_faults() noexcept;
  void clear() noexcept { slots_ = {}; }

  [[nodiscard]] bool active(ErrorSource source) const noexcept;
  [[nodiscard]] bool fault_active() const noexcept;
  [[nodiscard]] bool warning_active() const noexcept;
  [[nodiscard]] std::uint8_t error_register() const noexcept;
  // Code of the fault if one is active, else of the latest warning, else 0 (object 0x603F).
  [[nodiscard]] std::uint16_t error_code() const noexcept;

 private:
  struct Slot {
    DriveError error;
    bool active = false;
    bool cause_present = false;
    std::uint32_t sequence = 0;
  };
  std::array<Slot, kErrorSourceCount> slots_{};
  std::uint32_t sequence_ = 0;
};

}  // namespace krhr::sim
