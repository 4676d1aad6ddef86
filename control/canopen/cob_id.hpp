#pragma once

#include <cstdint>

namespace krhr::canopen {

// CiA 301 predefined connection set: COB-ID = function code + node id (1..127).
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kTpdo3Base = 0x380;
inline constexpr std::uint32_t kRpdo3Base = 0x400;
inline constexpr std::uint32_t kTpdo4Base = 0x480;
inline constexpr std::uint32_t kRpdo4Base = 0x500;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client (the drive answers)
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server (the host asks)
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

inline constexpr std::uint8_t kMinNodeId = 1;
inline constexpr std::uint8_t kMaxNodeId = 127;

constexpr bool is_valid_node_id(int node_id) noexcept {
  return node_id >= kMinNodeId && node_id <= kMaxNodeId;
}

constexpr std::uint32_t function_code(std::uint32_t cob_id) noexcept {
  return cob_id & 0x780u;
}
constexpr std::uint8_t node_of(std::uint32_t cob_id) noexcept {
  return static_cast<std::uint8_t>(cob_id & 0x7Fu);
}

}  // namespace krhr::canopen
