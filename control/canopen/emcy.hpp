#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "control/can/can_frame.hpp"

namespace krhr::canopen {

// An emergency message (CiA 301): COB-ID 0x080 + node, error code u16, error register
// 0x1001 u8, five manufacturer-specific bytes. Code 0x0000 means "error reset / no error".
struct Emcy {
  std::uint8_t node_id = 0;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
};

// CiA 301 fixes the EMCY at 8 data bytes.
inline constexpr std::uint8_t kEmcyBytes = 8;

// True for a data frame on an EMCY COB-ID (0x081..0x0FF), whatever its length.
[[nodiscard]] bool is_emcy_cob_id(const can::CanFrame& frame) noexcept;

// Decodes an EMCY frame; nullopt when the frame is no EMCY (SYNC, wrong COB-ID) or not the 8
// bytes CiA 301 prescribes: such a frame is reported by the caller, never trusted.
[[nodiscard]] std::optional<Emcy> decode_emcy(const can::CanFrame& frame) noexcept;

// Text of an error code: the exact CiA 301 / CiA 402 entry where known, else the text of its
// class ("current, device output side" for 0x23xx). Static storage: safe in the cycle.
[[nodiscard]] std::string_view emcy_code_text(std::uint16_t error_code) noexcept;

// Text of the first set bit of the error register 0x1001 (generic, current, voltage, ...).
[[nodiscard]] std::string_view error_register_text(std::uint8_t error_register) noexcept;

}  // namespace krhr::canopen
