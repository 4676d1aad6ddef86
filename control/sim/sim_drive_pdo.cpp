#include "control/sim/sim_drive_pdo.hpp"

namespace krhr::sim {
namespace {

// Resolves a mapping entry to the object it names; kNoEntry when it cannot be used.
PdoMapEntry resolve(const ObjectDictionary& od, std::uint32_t value,
                    PdoMapping direction) noexcept {
  const auto index = static_cast<std::uint16_t>(value >> 16);
  const auto sub = static_cast<std::uint8_t>((value >> 8) & 0xFF);
  const auto bits = static_cast<std::uint8_t>(value & 0xFF);
  const EntryId id = od.find(index, sub);
  if (id == kNoEntry) return {};
  const ObjectEntry& e = od.entry(id);
  if (e.pdo != direction || bits == 0 || bits != 8 * size_of(e.type)) return {};
  return PdoMapEntry{id, static_cast<std::uint8_t>(bits / 8)};
}

std::uint32_t value_at(const ObjectDictionary& od, std::uint16_t index, std::uint8_t sub) {
  const EntryId id = od.find(index, sub);
  return id == kNoEntry ? 0 : od.value(id);
}

}  // namespace

void load_pdo(const ObjectDictionary& od, PdoChannel& ch) noexcept {
  const std::uint32_t cob = value_at(od, ch.comm_index, 1);
  ch.enabled = (cob & kPdoInvalidBit) == 0;
  ch.cob_id = static_cast<std::uint16_t>(cob & 0x7FF);
  ch.transmission_type = static_cast<std::uint8_t>(value_at(od, ch.comm_index, 2));
  ch.inhibit_100us = static_cast<std::uint16_t>(value_at(od, ch.comm_index, 3));
  ch.event_timer_ms = static_cast<std::uint16_t>(value_at(od, ch.comm_index, 5));
  ch.sync_start = static_cast<std::uint8_t>(value_at(od, ch.comm_index, 6));

  const auto count = static_cast<std::uint8_t>(value_at(od, ch.map_index, 0));
  ch.count = 0;
  ch.length_bytes = 0;
  ch.map = {};
  for (std::uint8_t i = 0; i < count && i < kMaxMappedObjects; ++i) {
    const PdoMapEntry e =
        resolve(od, value_at(od, ch.map_index, static_cast<std::uint8_t>(i + 1)), ch.direction);
    if (e.entry == kNoEntry || ch.length_bytes + e.bytes > kMaxPdoBytes) {
      ch.count = 0;
      ch.length_bytes = 0;
      return;
    }
    ch.map[i] = e;
    ch.length_bytes = static_cast<std::uint8_t>(ch.length_bytes + e.bytes);
    ch.count = static_cast<std::uint8_t>(i + 1);
  }
}

bool is_restricted_cob_id(std::uint32_t id) noexcept {
  return id == 0x000 || (id >= 0x001 && id <= 0x07F) || (id >= 0x101 && id <= 0x180) ||
         (id >= 0x581 && id <= 0x5FF) || (id >= 0x601 && id <= 0x67F) ||
         (id >= 0x6E0 && id <= 0x6FF) || (id >= 0x701 && id <= 0x7FF);
}

SdoAbort check_pdo_cob_id(std::uint32_t current, std::uint32_t value) noexcept {
  if ((value & kPdoExtendedFrameBit) != 0) return SdoAbort::kInvalidValue;
  if ((value & 0x1FFFF800u) != 0) return SdoAbort::kInvalidValue;
  const bool was_valid = (current & kPdoInvalidBit) == 0;
  const bool valid = (value & kPdoInvalidBit) == 0;
  if (!valid) return SdoAbort::kNone;
  if (is_restricted_cob_id(value & 0x7FF)) return SdoAbort::kInvalidValue;
  // CiA 301: the identifier may not change while the PDO exists.
  if (was_valid && (value & 0x7FF) != (current & 0x7FF)) return SdoAbort::kInvalidValue;
  return SdoAbort::kNone;
}

SdoAbort check_transmission_type(std::uint8_t type) noexcept {
  // 241..251 are reserved; 252/253 (RTR-only) are not supported by this drive.
  return is_synchronous(type) || is_event_driven(type) ? SdoAbort::kNone : SdoAbort::kInvalidValue;
}

SdoAbort check_mapping_entry(const ObjectDictionary& od, std::uint32_t value,
                             PdoMapping direction) noexcept {
  if (value == 0) return SdoAbort::kNone;
  const auto index = static_cast<std::uint16_t>(value >> 16);
  const auto sub = static_cast<std::uint8_t>((value >> 8) & 0xFF);
  if (od.find(index, sub) == kNoEntry) return SdoAbort::kNoObject;
  return resolve(od, value, direction).entry == kNoEntry ? SdoAbort::kNotMappable : SdoAbort::kNone;
}

SdoAbort check_mapping_count(const ObjectDictionary& od, std::uint16_t map_index,
                             PdoMapping direction, std::uint8_t count) noexcept {
  std::size_t bytes = 0;
  for (std::uint8_t i = 1; i <= count; ++i) {
    const PdoMapEntry e = resolve(od, value_at(od, map_index, i), direction);
    if (e.entry == kNoEntry) return SdoAbort::kNotMappable;
    bytes += e.bytes;
  }
  return bytes > kMaxPdoBytes ? SdoAbort::kMappingTooLong : SdoAbort::kNone;
}

std::uint8_t pack_pdo(const ObjectDictionary& od, const PdoChannel& ch,
                      std::array<std::uint8_t, kMaxPdoBytes>& out) noexcept {
  out = {};
  std::size_t at = 0;
  for (std::size_t i = 0; i < ch.count; ++i) {
    const std::uint32_t v = od.value(ch.map[i].entry);
    for (std::size_t b = 0; b < ch.map[i].bytes; ++b)
      out[at++] = static_cast<std::uint8_t>(v >> (8 * b));
  }
  return ch.length_bytes;
}

SdoAbort unpack_pdo(ObjectDictionary& od, const PdoChannel& ch,
                    std::span<const std::uint8_t> data) noexcept {
  SdoAbort first = SdoAbort::kNone;
  std::size_t at = 0;
  for (std::size_t i = 0; i < ch.count; ++i) {
    const SdoAbort verdict = od.write(ch.map[i].entry, data.subspan(at, ch.map[i].bytes));
    if (verdict != SdoAbort::kNone && first == SdoAbort::kNone) first = verdict;
    at += ch.map[i].bytes;
  }
  return first;
}

}  // namespace krhr::sim
