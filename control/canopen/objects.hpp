#pragma once

#include <cstdint>

namespace krhr::canopen {

// Object dictionary indices the host uses (CiA 301 communication profile, CiA 402 drive profile).
namespace od {
// CiA 301
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kConsumerHeartbeatTime = 0x1016;  // sub n: (node << 16) | ms
inline constexpr std::uint16_t kProducerHeartbeatTime = 0x1017;  // u16 ms
inline constexpr std::uint16_t kRpdoCommunication = 0x1400;      // + (n - 1)
inline constexpr std::uint16_t kRpdoMapping = 0x1600;
inline constexpr std::uint16_t kTpdoCommunication = 0x1800;
inline constexpr std::uint16_t kTpdoMapping = 0x1A00;
// PDO communication parameter subindices.
inline constexpr std::uint8_t kPdoCobId = 1;
inline constexpr std::uint8_t kPdoTransmissionType = 2;
inline constexpr std::uint8_t kPdoInhibitTime = 3;               // TPDO only, in 100 us
inline constexpr std::uint8_t kPdoSyncStart = 6;                 // TPDO only: first SYNC counter
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x8000'0000u;  // bit 31: PDO disabled
inline constexpr std::uint32_t kPdoCobIdNoRtr = 0x4000'0000u;    // bit 30: no RTR allowed

// CiA 402
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;  // i16
inline constexpr std::uint16_t kControlword = 0x6040;            // u16
inline constexpr std::uint16_t kStatusword = 0x6041;             // u16
inline constexpr std::uint16_t kQuickStopOption = 0x605A;        // i16
inline constexpr std::uint16_t kModesOfOperation = 0x6060;       // i8
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;           // i32 counts
inline constexpr std::uint16_t kVelocityActual = 0x606C;           // i32 drive velocity units
inline constexpr std::uint16_t kTargetTorque = 0x6071;             // i16 per mille
inline constexpr std::uint16_t kRatedTorque = 0x6076;              // u32 mN m
inline constexpr std::uint16_t kTorqueActual = 0x6077;             // i16 per mille
inline constexpr std::uint16_t kSiUnitVelocity = 0x60A9;           // u32
inline constexpr std::uint16_t kInterpolationTimePeriod = 0x60C2;  // sub 1 u8 value, sub 2 i8 exp

inline constexpr std::int8_t kModeCyclicSynchronousTorque = 10;
}  // namespace od

}  // namespace krhr::canopen
