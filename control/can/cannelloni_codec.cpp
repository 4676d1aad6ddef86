#include "control/can/cannelloni_codec.hpp"

#include <algorithm>

namespace krhr::can::cannelloni {
namespace {

std::uint32_t load_be32(const std::uint8_t* p) noexcept {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

void store_be32(std::uint8_t* p, std::uint32_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

FrameKind kind_of(std::uint32_t can_id, bool fd, std::size_t length) noexcept {
  if ((can_id & kErrFlag) != 0) return FrameKind::kError;
  if ((can_id & kEffFlag) != 0) return FrameKind::kExtended;
  if (fd) return FrameKind::kFd;
  if (length > kMaxDlc) return FrameKind::kBadLength;
  if ((can_id & kEffMask) > kMaxStandardId) return FrameKind::kBadId;
  return FrameKind::kStandard;
}

}  // namespace

std::string_view to_string(DecodeError error) noexcept {
  switch (error) {
    case DecodeError::kNone:
      return "no error";
    case DecodeError::kTooShort:
      return "packet shorter than the 5-byte header";
    case DecodeError::kBadVersion:
      return "not cannelloni format version 2";
    case DecodeError::kBadOpCode:
      return "op code is not DATA";
    case DecodeError::kTruncated:
      return "a frame runs past the end of the packet";
    case DecodeError::kTrailingBytes:
      return "bytes after the announced frames";
    case DecodeError::kTooManyFrames:
      return "more frames than the receiver holds";
  }
  return "malformed packet";
}

DecodeResult decode_packet(std::span<const std::uint8_t> packet,
                           std::span<DecodedFrame> out) noexcept {
  DecodeResult result;
  const auto fail = [&](DecodeError e) {
    result.error = e;
    result.count = 0;
    return result;
  };
  if (packet.size() < kHeaderBytes) return fail(DecodeError::kTooShort);
  if (packet[0] != kVersion) return fail(DecodeError::kBadVersion);
  if (packet[1] != kOpData) return fail(DecodeError::kBadOpCode);
  result.seq_no = packet[2];
  const std::size_t count = (std::size_t{packet[3]} << 8) | packet[4];
  if (count > out.size()) return fail(DecodeError::kTooManyFrames);

  std::size_t at = kHeaderBytes;
  for (std::size_t i = 0; i < count; ++i) {
    if (packet.size() - at < kFrameHeaderBytes) return fail(DecodeError::kTruncated);
    const std::uint32_t can_id = load_be32(&packet[at]);
    const std::uint8_t len_byte = packet[at + 4];
    at += kFrameHeaderBytes;
    const bool fd = (len_byte & kFdLengthFlag) != 0;
    const std::size_t length = len_byte & static_cast<std::uint8_t>(~kFdLengthFlag);
    if (fd) {
      if (at >= packet.size()) return fail(DecodeError::kTruncated);
      ++at;  // CAN FD flags
    }
    // As cannelloni parses it: a frame with the RTR flag carries no data section.
    const bool remote = (can_id & kRtrFlag) != 0;
    const std::size_t data_bytes = remote ? 0 : length;
    if (packet.size() - at < data_bytes) return fail(DecodeError::kTruncated);

    DecodedFrame& d = out[i];
    d = DecodedFrame{};
    d.kind = kind_of(can_id, fd, length);
    d.frame.rtr = remote;
    d.frame.id = d.kind == FrameKind::kStandard ? (can_id & kMaxStandardId) : (can_id & kEffMask);
    d.frame.dlc = static_cast<std::uint8_t>(std::min<std::size_t>(length, kMaxDlc));
    std::copy_n(packet.begin() + static_cast<std::ptrdiff_t>(at),
                std::min<std::size_t>(data_bytes, kMaxDlc), d.frame.data.begin());
    at += data_bytes;
  }
  if (at != packet.size()) return fail(DecodeError::kTrailingBytes);
  result.count = count;
  return result;
}

std::size_t encoded_size(std::span<const CanFrame> frames) noexcept {
  std::size_t n = kHeaderBytes;
  for (const CanFrame& f : frames)
    n += kFrameHeaderBytes + (f.rtr ? 0 : f.dlc);
  return n;
}

std::size_t encode_packet(std::uint8_t seq_no, std::span<const CanFrame> frames,
                          std::span<std::uint8_t> out) noexcept {
  if (frames.size() > 0xFFFF) return 0;
  for (const CanFrame& f : frames) {
    if (f.id > kMaxStandardId || f.dlc > kMaxDlc) return 0;
  }
  const std::size_t size = encoded_size(frames);
  if (size > out.size()) return 0;
  out[0] = kVersion;
  out[1] = kOpData;
  out[2] = seq_no;
  out[3] = static_cast<std::uint8_t>(frames.size() >> 8);
  out[4] = static_cast<std::uint8_t>(frames.size());
  std::size_t at = kHeaderBytes;
  for (const CanFrame& f : frames) {
    store_be32(&out[at], f.id | (f.rtr ? kRtrFlag : 0u));
    out[at + 4] = f.dlc;
    at += kFrameHeaderBytes;
    if (!f.rtr) {
      std::copy_n(f.data.begin(), f.dlc, out.begin() + static_cast<std::ptrdiff_t>(at));
      at += f.dlc;
    }
  }
  return size;
}

}  // namespace krhr::can::cannelloni
