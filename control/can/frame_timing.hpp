#pragma once

#include <chrono>
#include <cstdint>

#include "control/can/can_frame.hpp"

// Bit times of classical CAN 2.0A frames (ISO 11898-1), for the simulated bus and the bus plan.
//
// A data or remote frame with an 11-bit identifier is, on the wire:
//   SOF(1) ID(11) RTR(1) IDE(1) r0(1) DLC(4) DATA(8 n; none for a remote frame) CRC(15)
//     -- bit stuffing applies here: after five equal bits the sender inserts one of the
//        opposite level, which counts towards the next run --
//   CRC delimiter(1) ACK slot(1) ACK delimiter(1) EOF(7) and the intermission(3) before the
//   next frame may start: 13 bits without stuffing.
// The CRC is CRC-15 (polynomial 0x4599, initial value 0) over SOF..DATA, unstuffed.
namespace krhr::can {

inline constexpr int kFrameTrailerBits = 13;  // CRC delimiter, ACK slot + delimiter, EOF, IFS

// CRC-15 of the frame's SOF..DATA bits.
[[nodiscard]] std::uint16_t frame_crc15(const CanFrame& frame) noexcept;

// Stuff bits the frame's SOF..CRC field needs.
[[nodiscard]] int frame_stuff_bits(const CanFrame& frame) noexcept;

// Exact bits of this frame on the wire, intermission included (51 for a SYNC without data).
// Never more than worst_case_frame_bits(dlc) = 55 + 10 n. The frame must be valid (id <= 0x7FF,
// dlc <= 8).
[[nodiscard]] int exact_frame_bits(const CanFrame& frame) noexcept;

// The most bits any frame with this identifier and length can take, whatever its data: the
// header (SOF..DLC) is known, so its stuffing is exact; data and CRC are taken as free bits
// stuffed as badly as possible. Between exact_frame_bits() of any such frame and 55 + 10 n.
// Remote frames carry no data. Set-up time only (not for the control thread's hot path,
// though it neither allocates nor throws).
[[nodiscard]] int worst_case_frame_bits(std::uint32_t id, std::uint8_t dlc,
                                        bool rtr = false) noexcept;

// Duration of `bits` at `bitrate_bit_s`, rounded up to whole nanoseconds.
[[nodiscard]] constexpr std::chrono::nanoseconds bits_duration(
    std::int64_t bits, std::uint32_t bitrate_bit_s) noexcept {
  return std::chrono::nanoseconds((bits * 1'000'000'000 + bitrate_bit_s - 1) / bitrate_bit_s);
}

// How long the frame occupies a bus at `bitrate_bit_s` (exact bits, intermission included).
[[nodiscard]] std::chrono::nanoseconds frame_duration(const CanFrame& frame,
                                                      std::uint32_t bitrate_bit_s) noexcept;

}  // namespace krhr::can
