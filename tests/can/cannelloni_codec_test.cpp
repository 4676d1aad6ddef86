#include "control/can/cannelloni_codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "tests/support/can_frames.hpp"

namespace krhr::can::cannelloni {
namespace {

using Bytes = std::vector<std::uint8_t>;

DecodeResult decode(const Bytes& packet, std::vector<DecodedFrame>& out) {
  out.assign(16, DecodedFrame{});
  return decode_packet(packet, out);
}

// The bytes written out by hand from the format description (doc/udp_format.md of
// cannelloni): version 2, op DATA, seq, count 2 (big-endian), then per frame the can_id
// big-endian, len, data.
TEST(CannelloniCodec, EncodesTheDocumentedLayout) {
  const std::array<CanFrame, 2> frames{krhr::test::can_frame(0x181, {0x11, 0x22, 0x33}),
                                       krhr::test::can_frame(0x080, {})};
  std::array<std::uint8_t, 64> out{};
  const std::size_t n = encode_packet(0x7E, frames, out);
  const Bytes expected{0x02, 0x00, 0x7E, 0x00, 0x02,                    // header
                       0x00, 0x00, 0x01, 0x81, 0x03, 0x11, 0x22, 0x33,  // TPDO1 of node 1
                       0x00, 0x00, 0x00, 0x80, 0x00};                   // SYNC
  ASSERT_EQ(n, expected.size());
  EXPECT_EQ(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)), expected);
  EXPECT_EQ(encoded_size(frames), expected.size());
}

TEST(CannelloniCodec, RemoteFramesCarryTheRtrFlagAndNoData) {
  CanFrame rtr;
  rtr.id = 0x701;
  rtr.rtr = true;
  rtr.dlc = 1;
  rtr.data[0] = 0xEE;  // not sent
  std::array<std::uint8_t, 16> out{};
  const std::size_t n = encode_packet(0, std::span<const CanFrame>(&rtr, 1), out);
  ASSERT_EQ(n, 10u);
  EXPECT_EQ(out[5], 0x40);  // RTR flag in the most significant byte
  EXPECT_EQ(out[8], 0x01);
  EXPECT_EQ(out[9], 0x01);  // dlc, no data follows

  std::vector<DecodedFrame> frames;
  const DecodeResult r = decode(Bytes(out.begin(), out.begin() + 10), frames);
  ASSERT_EQ(r.error, DecodeError::kNone);
  ASSERT_EQ(r.count, 1u);
  EXPECT_EQ(frames[0].kind, FrameKind::kStandard);
  EXPECT_TRUE(frames[0].frame.rtr);
  EXPECT_EQ(frames[0].frame.id, 0x701u);
  EXPECT_EQ(frames[0].frame.dlc, 1);
}

TEST(CannelloniCodec, RoundTripsEveryLengthAndIdentifier) {
  std::vector<CanFrame> frames;
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    CanFrame f;
    f.id = 0x7FFu - dlc * 0xF1u;
    f.dlc = dlc;
    for (std::uint8_t i = 0; i < dlc; ++i)
      f.data[i] = static_cast<std::uint8_t>(dlc * 16 + i);
    frames.push_back(f);
  }
  std::array<std::uint8_t, 256> out{};
  const std::size_t n = encode_packet(200, frames, out);
  ASSERT_GT(n, 0u);
  std::vector<DecodedFrame> decoded;
  const DecodeResult r =
      decode(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n)), decoded);
  ASSERT_EQ(r.error, DecodeError::kNone);
  EXPECT_EQ(r.seq_no, 200);
  ASSERT_EQ(r.count, frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(decoded[i].kind, FrameKind::kStandard);
    EXPECT_EQ(decoded[i].frame, frames[i]) << i;
  }
}

TEST(CannelloniCodec, RefusesFramesItCannotEncode) {
  std::array<std::uint8_t, 64> out{};
  CanFrame f = krhr::test::can_frame(0x800, {1});
  EXPECT_EQ(encode_packet(0, std::span<const CanFrame>(&f, 1), out), 0u);
  f = krhr::test::can_frame(0x100, {1});
  f.dlc = 9;
  EXPECT_EQ(encode_packet(0, std::span<const CanFrame>(&f, 1), out), 0u);
  f = krhr::test::can_frame(0x100, {1, 2, 3, 4, 5, 6, 7, 8});
  std::array<std::uint8_t, 17> small{};  // needs 18
  EXPECT_EQ(encode_packet(0, std::span<const CanFrame>(&f, 1), small), 0u);
}

TEST(CannelloniCodec, ClassifiesExtendedErrorAndFdFrames) {
  const Bytes packet{0x02, 0x00, 0x05, 0x00, 0x04,              // 4 frames
                     0x80, 0x12, 0x34, 0x56, 0x02, 0xAA, 0xBB,  // extended id 0x00123456
                     0x20, 0x00, 0x00, 0x40, 0x08, 0,    0,    0,
                     0,    0,    0,    0,    0,                       // error frame, bus-off class
                     0x00, 0x00, 0x01, 0x23, 0x82, 0x01, 0xC1, 0xC2,  // CAN FD, 2 bytes, flags 0x01
                     0x00, 0x00, 0x01, 0x81, 0x01, 0x5A};             // a classic TPDO1 after them
  std::vector<DecodedFrame> frames;
  const DecodeResult r = decode(packet, frames);
  ASSERT_EQ(r.error, DecodeError::kNone);
  ASSERT_EQ(r.count, 4u);
  EXPECT_EQ(frames[0].kind, FrameKind::kExtended);
  EXPECT_EQ(frames[0].frame.id, 0x00123456u);
  EXPECT_EQ(frames[1].kind, FrameKind::kError);
  EXPECT_EQ(frames[1].frame.id, 0x40u);
  EXPECT_EQ(frames[2].kind, FrameKind::kFd);
  EXPECT_EQ(frames[3].kind, FrameKind::kStandard);
  EXPECT_EQ(frames[3].frame, krhr::test::can_frame(0x181, {0x5A}));
}

TEST(CannelloniCodec, MarksClassicFramesWithImpossibleLengthOrId) {
  const Bytes packet{0x02, 0x00, 0x00, 0x00, 0x02,                             //
                     0x00, 0x00, 0x01, 0x81, 0x09, 1, 2, 3, 4, 5, 6, 7, 8, 9,  // 9 bytes
                     0x00, 0x00, 0x08, 0x00, 0x00};                            // 0x800 without EFF
  std::vector<DecodedFrame> frames;
  const DecodeResult r = decode(packet, frames);
  ASSERT_EQ(r.error, DecodeError::kNone);
  ASSERT_EQ(r.count, 2u);
  EXPECT_EQ(frames[0].kind, FrameKind::kBadLength);
  EXPECT_EQ(frames[1].kind, FrameKind::kBadId);
}

TEST(CannelloniCodec, RefusesMalformedPacketsWholly) {
  std::vector<DecodedFrame> frames;
  EXPECT_EQ(decode({0x02, 0x00, 0x00, 0x00}, frames).error, DecodeError::kTooShort);
  EXPECT_EQ(decode({0x01, 0x00, 0x00, 0x00, 0x00}, frames).error, DecodeError::kBadVersion);
  EXPECT_EQ(decode({0x02, 0x01, 0x00, 0x00, 0x00}, frames).error, DecodeError::kBadOpCode);
  // Count 2, one frame present.
  const Bytes truncated{0x02, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x01, 0x81, 0x00};
  DecodeResult r = decode(truncated, frames);
  EXPECT_EQ(r.error, DecodeError::kTruncated);
  EXPECT_EQ(r.count, 0u) << "nothing of a corrupt packet is delivered";
  // Data shorter than its len.
  EXPECT_EQ(
      decode({0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x01, 0x81, 0x04, 1, 2}, frames).error,
      DecodeError::kTruncated);
  // An FD frame whose flags byte is missing.
  EXPECT_EQ(decode({0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x01, 0x81, 0x80}, frames).error,
            DecodeError::kTruncated);
  EXPECT_EQ(
      decode({0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x01, 0x81, 0x00, 0xFF}, frames).error,
      DecodeError::kTrailingBytes);
  std::array<DecodedFrame, 1> one{};
  const Bytes two{0x02, 0x00, 0x00, 0x00, 0x02, 0, 0, 1, 0x81, 0, 0, 0, 1, 0x82, 0};
  EXPECT_EQ(decode_packet(two, one).error, DecodeError::kTooManyFrames);
  EXPECT_EQ(decode({0x02, 0x00, 0x09, 0x00, 0x00}, frames).error, DecodeError::kNone)
      << "an empty packet is valid";
}

TEST(CannelloniCodec, EveryPrefixOfAValidPacketIsRefusedNotMisread) {
  const std::array<CanFrame, 3> frames{krhr::test::can_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8}),
                                       krhr::test::can_frame(0x281, {9, 10, 11, 12}),
                                       krhr::test::can_frame(0x701, {5})};
  std::array<std::uint8_t, 64> out{};
  const std::size_t n = encode_packet(1, frames, out);
  std::vector<DecodedFrame> decoded;
  for (std::size_t len = 0; len < n; ++len) {
    const DecodeResult r =
        decode(Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(len)), decoded);
    EXPECT_NE(r.error, DecodeError::kNone) << len;
    EXPECT_EQ(r.count, 0u) << len;
  }
}

TEST(CannelloniCodec, BoundsHoldForTheLargestPacket) {
  EXPECT_EQ(kMaxFramesPerPacket, (kMaxPacketBytes - 5) / 5);
  // A packet of remote frames filling a datagram decodes into a buffer of that size.
  const std::size_t count = kMaxFramesPerPacket;
  Bytes packet{0x02, 0x00, 0x00, static_cast<std::uint8_t>(count >> 8),
               static_cast<std::uint8_t>(count)};
  for (std::size_t i = 0; i < count; ++i) {
    packet.insert(packet.end(), {0x40, 0x00, 0x07, 0x01, 0x01});
  }
  ASSERT_LE(packet.size(), kMaxPacketBytes);
  std::vector<DecodedFrame> out(kMaxFramesPerPacket);
  const DecodeResult r = decode_packet(packet, out);
  ASSERT_EQ(r.error, DecodeError::kNone);
  EXPECT_EQ(r.count, count);
  EXPECT_TRUE(out.back().frame.rtr);
}

}  // namespace
}  // namespace krhr::can::cannelloni
