#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace krhr::sim {

enum class DataType : std::uint8_t { kU8, kI8, kU16, kI16, kU32, kI32, kVisibleString };

enum class Access : std::uint8_t {
  kConst,  // read-only, never changes
  kRo,     // read-only, the device updates it
  kRw,
};

// Which PDO direction an object may be mapped into.
enum class PdoMapping : std::uint8_t { kNone, kRx, kTx };

// Bytes of a numeric type; 0 for strings (their length is the current text's).
constexpr std::size_t size_of(DataType type) noexcept {
  switch (type) {
    case DataType::kU8:
    case DataType::kI8:
      return 1;
    case DataType::kU16:
    case DataType::kI16:
      return 2;
    case DataType::kU32:
    case DataType::kI32:
      return 4;
    case DataType::kVisibleString:
      return 0;
  }
  return 0;
}

constexpr bool is_signed(DataType type) noexcept {
  return type == DataType::kI8 || type == DataType::kI16 || type == DataType::kI32;
}

// The description of one (index, sub-index) of an object dictionary. Numeric values are kept
// as the bit pattern of their type in a uint32; min/max bound writes (inclusive, as numbers).
struct ObjectEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  DataType type = DataType::kU8;
  Access access = Access::kConst;
  PdoMapping pdo = PdoMapping::kNone;
  std::uint32_t default_value = 0;
  std::int64_t min = 0;
  std::int64_t max = 0;
  std::string_view default_text{};  // kVisibleString only
};

// Sign-extends a stored bit pattern to its numeric value.
constexpr std::int64_t numeric_value(DataType type, std::uint32_t raw) noexcept {
  switch (type) {
    case DataType::kI8:
      return static_cast<std::int8_t>(raw & 0xFFu);
    case DataType::kI16:
      return static_cast<std::int16_t>(raw & 0xFFFFu);
    case DataType::kI32:
      return static_cast<std::int32_t>(raw);
    case DataType::kU8:
      return raw & 0xFFu;
    case DataType::kU16:
      return raw & 0xFFFFu;
    case DataType::kU32:
    case DataType::kVisibleString:
      return raw;
  }
  return raw;
}

}  // namespace krhr::sim
