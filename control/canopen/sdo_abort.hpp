#pragma once

#include <cstdint>
#include <string_view>

namespace krhr::canopen {

// SDO abort codes (CiA 301, table "SDO abort codes") that the host sends itself.
inline constexpr std::uint32_t kAbortToggleBit = 0x0503'0000u;
inline constexpr std::uint32_t kAbortTimeout = 0x0504'0000u;
inline constexpr std::uint32_t kAbortCommandSpecifier = 0x0504'0001u;
inline constexpr std::uint32_t kAbortOutOfMemory = 0x0504'0005u;
inline constexpr std::uint32_t kAbortLengthMismatch = 0x0607'0010u;
inline constexpr std::uint32_t kAbortGeneral = 0x0800'0000u;

// The CiA 301 text of an abort code; "unknown abort code" for codes outside the table.
[[nodiscard]] std::string_view sdo_abort_text(std::uint32_t code) noexcept;

}  // namespace krhr::canopen
