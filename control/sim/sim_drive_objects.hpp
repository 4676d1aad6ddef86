#pragma once

#include <cstdint>
#include <vector>

#include "control/sim/object_dictionary_entry.hpp"
#include "control/sim/sim_drive_config.hpp"

namespace krhr::sim {

// Indices of the objects the simulated drive implements.
namespace obj {
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kErrorHistory = 0x1003;
inline constexpr std::uint16_t kDeviceName = 0x1008;
inline constexpr std::uint16_t kSoftwareVersion = 0x100A;
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;
inline constexpr std::uint16_t kIdentity = 0x1018;
inline constexpr std::uint16_t kRpdoComm = 0x1400;  // + PDO number - 1
inline constexpr std::uint16_t kRpdoMap = 0x1600;
inline constexpr std::uint16_t kTpdoComm = 0x1800;
inline constexpr std::uint16_t kTpdoMap = 0x1A00;
inline constexpr std::uint16_t kLabel = 0x2F00;  // simulation only: VISIBLE_STRING, rw
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kQuickStopOption = 0x605A;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kTargetPosition = 0x607A;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kTargetTorque = 0x6071;
inline constexpr std::uint16_t kMaxTorque = 0x6072;
inline constexpr std::uint16_t kRatedTorque = 0x6076;
inline constexpr std::uint16_t kTorqueActual = 0x6077;
inline constexpr std::uint16_t kVelocityUnit = 0x60A9;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
inline constexpr std::uint16_t kInterpolationPeriod = 0x60C2;
inline constexpr std::uint16_t kSupportedDriveModes = 0x6502;
}  // namespace obj

inline constexpr std::uint32_t kVendorIdMaxon = 0x000000FB;
inline constexpr std::uint32_t kDeviceTypeServoDrive = 0x00020192;  // CiA 402, servo drive
inline constexpr std::int8_t kModeCyclicSynchronousTorque = 10;
inline constexpr std::uint8_t kPdoCount = 4;           // RPDO1..4 and TPDO1..4
inline constexpr std::uint8_t kErrorHistoryDepth = 8;  // 0x1003 sub 1..8

// The drive's object dictionary with its defaults (the values after power-up). String
// entries view the config's texts: keep `config` alive while building the dictionary.
[[nodiscard]] std::vector<ObjectEntry> sim_drive_objects(const SimDriveConfig& config);

// Modes of operation 0x6060 accepts: 0 (none), 1 pp, 3 pv, 6 hm, 8 csp, 9 csv, 10 cst.
// Only 10 produces torque.
[[nodiscard]] bool is_accepted_mode(std::int8_t mode) noexcept;

}  // namespace krhr::sim
