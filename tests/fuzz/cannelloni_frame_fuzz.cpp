#include <algorithm>
#include <array>
#include <vector>

#include "control/can/cannelloni_codec.hpp"
#include "tests/fuzz/harness.hpp"

namespace krhr::fuzz {

namespace cannelloni = can::cannelloni;

// One UDP packet as a cannelloni peer sends it. A refused packet yields no frames and an error
// with a text; an accepted one announced what it holds, every frame is within its kind's ranges,
// and a packet of classic frames encodes back to the very bytes received. A receiver with room
// for one frame fewer than announced refuses it (never writes past its buffer).
void cannelloni_frame(Input data) {
  static std::array<cannelloni::DecodedFrame, cannelloni::kMaxFramesPerPacket> frames;
  const cannelloni::DecodeResult r = cannelloni::decode_packet(data, frames);
  if (r.error != cannelloni::DecodeError::kNone) {
    check(r.count == 0, "a refused packet yielded frames");
    check(!cannelloni::to_string(r.error).empty(), "a refusal without a text");
    return;
  }
  check(data.size() >= cannelloni::kHeaderBytes, "a packet shorter than its header accepted");
  check(r.seq_no == data[2], "sequence number changed");
  check(r.count == ((std::size_t{data[3]} << 8) | data[4]), "frame count not the announced one");

  std::vector<can::CanFrame> classic;
  bool all_classic = true;
  for (std::size_t i = 0; i < r.count; ++i) {
    const cannelloni::DecodedFrame& d = frames[i];
    check(d.frame.dlc <= can::kMaxDlc, "dlc above 8");
    if (d.frame.rtr) {
      for (auto b : d.frame.data)
        check(b == 0, "a remote frame carries data");
    }
    if (d.kind == cannelloni::FrameKind::kStandard) {
      check(d.frame.id <= can::kMaxStandardId, "a standard frame with a 29-bit id");
      classic.push_back(d.frame);
    } else {
      check(d.frame.id <= cannelloni::kEffMask, "an id above 29 bits");
      all_classic = false;
    }
  }
  if (all_classic) {
    std::vector<std::uint8_t> again(cannelloni::encoded_size(classic));
    const std::size_t n = cannelloni::encode_packet(r.seq_no, classic, again);
    check(n == data.size() && std::equal(again.begin(), again.end(), data.begin()),
          "classic frames do not encode back to the packet");
  }
  if (r.count > 0) {
    const auto small = std::span(frames).first(r.count - 1);
    const cannelloni::DecodeResult refused = cannelloni::decode_packet(data, small);
    check(refused.error == cannelloni::DecodeError::kTooManyFrames && refused.count == 0,
          "a packet larger than the receiver's buffer was not refused");
  }
}

}  // namespace krhr::fuzz
