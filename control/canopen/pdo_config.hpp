#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "control/canopen/sdo_client.hpp"

namespace krhr::canopen {

// One object mapped into a PDO: CiA 301 mapping entry (index << 16) | (subindex << 8) | bits.
struct PdoMapEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t bits = 0;
  [[nodiscard]] constexpr std::uint32_t encoded() const noexcept {
    return (std::uint32_t{index} << 16) | (std::uint32_t{subindex} << 8) | bits;
  }
};

enum class PdoDirection : std::uint8_t { kReceive, kTransmit };  // as the drive sees it

// Communication + mapping parameters of one PDO of one node.
struct PdoConfig {
  PdoDirection direction = PdoDirection::kTransmit;
  std::uint8_t number = 1;  // 1..512; the predefined connection set covers 1..4
  std::uint32_t cob_id = 0;
  std::uint8_t transmission_type = 1;  // 1..240: every Nth SYNC
  std::vector<PdoMapEntry> entries;

  [[nodiscard]] std::uint16_t communication_index() const noexcept;
  [[nodiscard]] std::uint16_t mapping_index() const noexcept;
  [[nodiscard]] std::size_t data_bytes() const noexcept;
  [[nodiscard]] std::string name() const;  // "TPDO2"
};

// The krhr maps (DESIGN section 3; the same on the simulated drive).
// RPDO1: controlword 0x6040 u16 + target torque 0x6071 i16 (per mille), synchronous.
[[nodiscard]] PdoConfig rpdo1_config(std::uint8_t node_id);
// TPDO1: position actual 0x6064 i32 + velocity actual 0x606C i32, every SYNC.
[[nodiscard]] PdoConfig tpdo1_config(std::uint8_t node_id);
// TPDO2: statusword 0x6041 u16 + torque actual 0x6077 i16, every `every_n_sync` SYNC.
[[nodiscard]] PdoConfig tpdo2_config(std::uint8_t node_id, std::uint8_t every_n_sync);

// The COB-ID bits a read-back must reproduce: bit 31 (PDO not valid), bit 29 (frame type) and
// the 11-bit identifier. Bit 30 (TPDO: no RTR allowed; RPDO: reserved) and the 29-bit
// identifier bits 11..28 (meaningless with an 11-bit frame) are the drive's to report.
inline constexpr std::uint32_t kCobIdComparedBits = 0xA000'07FFu;
[[nodiscard]] constexpr bool cob_id_matches(std::uint32_t written, std::uint32_t read) noexcept {
  return ((written ^ read) & kCobIdComparedBits) == 0;
}

// The CiA 301 re-mapping procedure, every write read back: a valid PDO first disabled under its
// present identifier (CiA 301 forbids changing it while valid), then the COB-ID with bit 31,
// transmission type, inhibit time 0 (TPDO), mapping count 0, the entries, the count, COB-ID
// enabled. Throws ConfigMismatchError (read-back differs) or SdoError.
void configure_pdo(SdoClient& sdo, const PdoConfig& pdo);

// Sets bit 31 of the PDO's COB-ID (read back) so it never loads the bus. A node without that
// PDO (abort "object does not exist") is fine: returns false. A drive that enables its PDOs at
// power-up (EPOS4: 4 RPDOs and 4 TPDOs) gets them switched off here.
bool disable_pdo(SdoClient& sdo, PdoDirection direction, std::uint8_t number);

}  // namespace krhr::canopen
