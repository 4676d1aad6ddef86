#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "control/sim/object_dictionary.hpp"

namespace krhr::sim {

inline constexpr std::size_t kMaxMappedObjects = 8;
inline constexpr std::size_t kMaxPdoBytes = 8;
inline constexpr std::uint32_t kPdoInvalidBit = 0x80000000u;  // COB-ID bit 31: PDO disabled
inline constexpr std::uint32_t kPdoExtendedFrameBit = 0x20000000u;

struct PdoMapEntry {
  EntryId entry = kNoEntry;
  std::uint8_t bytes = 0;
};

// One PDO as its communication (0x1400+/0x1800+) and mapping (0x1600+/0x1A00+) objects
// define it, resolved against the dictionary for use on every frame.
struct PdoChannel {
  std::uint16_t comm_index = 0;
  std::uint16_t map_index = 0;
  PdoMapping direction = PdoMapping::kRx;
  bool enabled = false;
  std::uint16_t cob_id = 0;
  std::uint8_t transmission_type = 0;
  std::uint16_t inhibit_100us = 0;   // TPDO only
  std::uint16_t event_timer_ms = 0;  // TPDO only
  std::uint8_t sync_start = 0;       // TPDO only (sub 6): first SYNC counter value; 0 unused
  std::uint8_t count = 0;
  std::array<PdoMapEntry, kMaxMappedObjects> map{};
  std::uint8_t length_bytes = 0;
};

// Transmission types: 0 acyclic synchronous, 1..240 every Nth SYNC, 254/255 event-driven.
[[nodiscard]] constexpr bool is_synchronous(std::uint8_t type) noexcept {
  return type <= 240;
}
[[nodiscard]] constexpr bool is_event_driven(std::uint8_t type) noexcept {
  return type >= 254;
}

// Re-reads the channel's communication and mapping objects (comm_index, map_index and
// direction must be set). Unresolvable mapping entries leave the PDO empty.
void load_pdo(const ObjectDictionary& od, PdoChannel& channel) noexcept;

// CiA 301 COB-IDs no PDO may use (NMT, SYNC/EMCY range below 0x080, SDO, heartbeat, ...).
[[nodiscard]] bool is_restricted_cob_id(std::uint32_t id) noexcept;

// Checks a write to sub 1 (COB-ID) of a PDO communication object holding `current`.
[[nodiscard]] SdoAbort check_pdo_cob_id(std::uint32_t current, std::uint32_t value) noexcept;
// Checks a write to sub 2 (transmission type).
[[nodiscard]] SdoAbort check_transmission_type(std::uint8_t type) noexcept;
// Checks one mapping entry (index << 16 | sub << 8 | bit length) for a PDO direction:
// kNoObject for an absent object, kNotMappable when it may not go into this PDO or the
// length differs from the object's. 0 (an empty entry) is accepted.
[[nodiscard]] SdoAbort check_mapping_entry(const ObjectDictionary& od, std::uint32_t value,
                                           PdoMapping direction) noexcept;
// Checks a write of `count` to sub 0 of the mapping object `map_index`.
[[nodiscard]] SdoAbort check_mapping_count(const ObjectDictionary& od, std::uint16_t map_index,
                                           PdoMapping direction, std::uint8_t count) noexcept;

// Copies the mapped values into `out`; returns the PDO length in bytes.
std::uint8_t pack_pdo(const ObjectDictionary& od, const PdoChannel& channel,
                      std::array<std::uint8_t, kMaxPdoBytes>& out) noexcept;
// Writes the mapped values from `data` (at least length_bytes long) through the dictionary's
// checks and hooks. Returns the first refusal, kNone when every value was taken.
SdoAbort unpack_pdo(ObjectDictionary& od, const PdoChannel& channel,
                    std::span<const std::uint8_t> data) noexcept;

}  // namespace krhr::sim
