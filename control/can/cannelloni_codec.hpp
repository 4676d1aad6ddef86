#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "control/can/can_frame.hpp"

// The cannelloni UDP format, version 2 (the packets a `cannelloni` daemon exchanges to tunnel a
// SocketCAN bus over UDP). Everything is big-endian:
//   header  version u8 (= 2), op_code u8 (0 = DATA), seq_no u8, count u16;
//   then `count` frames: can_id u32 (linux/can.h: bit 31 EFF, bit 30 RTR, bit 29 ERR),
//   len u8 (bit 7 set: a CAN FD frame, then a flags u8 follows), then len data bytes
//   (none for a remote frame).
// Pure functions without I/O or allocation, so that they can be tested and fuzzed alone.
namespace krhr::can::cannelloni {

inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::uint8_t kOpData = 0;
inline constexpr std::size_t kHeaderBytes = 5;
inline constexpr std::size_t kFrameHeaderBytes = 5;  // can_id + len
inline constexpr std::uint32_t kEffFlag = 0x8000'0000u;
inline constexpr std::uint32_t kRtrFlag = 0x4000'0000u;
inline constexpr std::uint32_t kErrFlag = 0x2000'0000u;
inline constexpr std::uint32_t kEffMask = 0x1FFF'FFFFu;
inline constexpr std::uint8_t kFdLengthFlag = 0x80;
inline constexpr std::size_t kMaxFdDataBytes = 64;

// The largest UDP payload, and the most frames a packet of that size can hold (remote frames
// take 5 bytes each): a decode buffer of this many frames never overflows.
inline constexpr std::size_t kMaxPacketBytes = 65'507;
inline constexpr std::size_t kMaxFramesPerPacket =
    (kMaxPacketBytes - kHeaderBytes) / kFrameHeaderBytes;

// What one frame of a packet is. Only kStandard is a frame krhr uses (`frame` holds it, data or
// remote); kError carries the error frame's id bits (CAN_ERR_MASK) in frame.id and its 8 data
// bytes; the others are skipped by the receiver (their `frame` holds the id and at most the
// first 8 data bytes).
enum class FrameKind : std::uint8_t {
  kStandard,   // classic frame, 11-bit identifier
  kExtended,   // 29-bit identifier (EFF flag)
  kError,      // error frame (ERR flag): decode with socketcan_codec's decode_error_frame
  kFd,         // CAN FD frame
  kBadLength,  // classic frame announcing more than 8 data bytes
  kBadId,      // classic frame without the EFF flag whose identifier has more than 11 bits
};

struct DecodedFrame {
  FrameKind kind = FrameKind::kStandard;
  CanFrame frame;
};

enum class DecodeError : std::uint8_t {
  kNone,
  kTooShort,       // fewer bytes than the 5-byte header
  kBadVersion,     // version other than 2
  kBadOpCode,      // op code other than DATA
  kTruncated,      // a frame's header or data runs past the end of the packet
  kTrailingBytes,  // bytes left after the announced frames
  kTooManyFrames,  // more frames than the output span holds
};

[[nodiscard]] std::string_view to_string(DecodeError error) noexcept;

struct DecodeResult {
  DecodeError error = DecodeError::kNone;
  std::uint8_t seq_no = 0;
  std::size_t count = 0;  // frames written to the output; 0 unless error == kNone
};

// Decodes one packet into `out` (at most out.size() frames). A packet that is malformed in any
// way yields an error and no frames: nothing of a corrupt packet is trusted.
[[nodiscard]] DecodeResult decode_packet(std::span<const std::uint8_t> packet,
                                         std::span<DecodedFrame> out) noexcept;

// Bytes encode_packet() needs for `frames` (classic frames; remote frames carry no data).
[[nodiscard]] std::size_t encoded_size(std::span<const CanFrame> frames) noexcept;

// Writes a DATA packet with `frames` into `out`; returns its size, or 0 (nothing usable
// written) when `out` is too small, a frame is invalid (id above 0x7FF, dlc above 8) or there
// are more than 65535 frames.
[[nodiscard]] std::size_t encode_packet(std::uint8_t seq_no, std::span<const CanFrame> frames,
                                        std::span<std::uint8_t> out) noexcept;

}  // namespace krhr::can::cannelloni
