#pragma once

#include <array>
#include <cstdint>

namespace krhr::can {

// One classical CAN frame with an 11-bit identifier (CANopen uses no extended ids here).
struct CanFrame {
  std::uint32_t id = 0;  // 11-bit identifier (the CANopen COB-ID), 0..0x7FF
  std::uint8_t dlc = 0;  // number of data bytes, 0..8
  bool rtr = false;      // remote transmission request
  std::array<std::uint8_t, 8> data{};

  friend bool operator==(const CanFrame&, const CanFrame&) = default;
};

inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint8_t kMaxDlc = 8;

// Worst-case bits on the wire for a frame with n data bytes, bit stuffing included
// (11-bit identifier): 55 + 10 n. Used for every bus-load figure in krhr.
constexpr int worst_case_frame_bits(int data_bytes) noexcept {
  return 55 + 10 * data_bytes;
}

}  // namespace krhr::can
