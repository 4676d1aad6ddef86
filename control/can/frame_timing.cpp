#include "control/can/frame_timing.hpp"

#include <algorithm>
#include <array>

namespace krhr::can {
namespace {

constexpr int kHeaderBits = 19;  // SOF, 11 identifier bits, RTR, IDE, r0, 4 DLC bits
constexpr int kCrcBits = 15;

// Stuffing state: the level of the last bit on the wire and how many equal bits end there (a
// stuff bit starts a run of one).
struct Run {
  int level = -1;
  int length = 0;
  int stuffed = 0;
  void bit(int b) noexcept {
    length = b == level ? length + 1 : 1;
    level = b;
    if (length == 5) {
      ++stuffed;
      level = 1 - b;
      length = 1;
    }
  }
};

struct FieldAnalysis {
  std::uint16_t crc = 0;
  int bits = 0;  // SOF..CRC, unstuffed
  Run run;       // after the CRC (or after the header with header_only)
};

// One pass over SOF..DATA computing the CRC-15 and the stuffing together, then the CRC's own
// stuffing. `header_only`: stop after SOF..DLC (no CRC).
FieldAnalysis analyse(const CanFrame& f, bool header_only = false) noexcept {
  FieldAnalysis a;
  const auto put = [&a](std::uint32_t value, int width) noexcept {
    for (int b = width - 1; b >= 0; --b) {
      const int bit = static_cast<int>((value >> b) & 1u);
      const bool feedback = (bit ^ ((a.crc >> 14) & 1)) != 0;
      a.crc = static_cast<std::uint16_t>((a.crc << 1) & 0x7FFF);
      if (feedback) a.crc ^= 0x4599;
      a.run.bit(bit);
      ++a.bits;
    }
  };
  put(0, 1);  // SOF (dominant)
  put(f.id & kMaxStandardId, 11);
  put(f.rtr ? 1 : 0, 1);
  put(0, 1);  // IDE: standard frame
  put(0, 1);  // r0
  put(std::min(f.dlc, kMaxDlc), 4);
  if (header_only) return a;
  if (!f.rtr) {
    for (std::uint8_t i = 0; i < f.dlc && i < kMaxDlc; ++i)
      put(f.data[i], 8);
  }
  for (int b = kCrcBits - 1; b >= 0; --b)
    a.run.bit((a.crc >> b) & 1);
  a.bits += kCrcBits;
  return a;
}

// The most stuff bits `free_bits` arbitrary bits can need after `run` (the run length only
// matters, not its level): a stuff bit comes after five equal bits, and the stuff bit itself
// begins the next run, so the worst pattern stuffs every fourth bit once the first run closes.
int worst_stuff(int free_bits, int run_length) noexcept {
  // best[r]: most stuff bits in the bits still to come when the current run is r long.
  std::array<int, 6> best{};
  for (int k = 1; k <= free_bits; ++k) {
    std::array<int, 6> next{};
    for (int r = 1; r <= 4; ++r) {
      const int extend = r + 1 == 5 ? 1 + best[1] : best[r + 1];  // same level as the run
      const int change = best[1];                                 // opposite level
      next[r] = std::max(extend, change);
    }
    best = next;
  }
  return best[static_cast<std::size_t>(std::clamp(run_length, 1, 4))];
}

}  // namespace

std::uint16_t frame_crc15(const CanFrame& frame) noexcept {
  return analyse(frame).crc;
}

int frame_stuff_bits(const CanFrame& frame) noexcept {
  return analyse(frame).run.stuffed;
}

int exact_frame_bits(const CanFrame& frame) noexcept {
  const FieldAnalysis a = analyse(frame);
  return a.bits + a.run.stuffed + kFrameTrailerBits;
}

int worst_case_frame_bits(std::uint32_t id, std::uint8_t dlc, bool rtr) noexcept {
  CanFrame header;
  header.id = id & kMaxStandardId;
  header.dlc = std::min(dlc, kMaxDlc);
  header.rtr = rtr;
  const FieldAnalysis a = analyse(header, true);
  const int free_bits = (rtr ? 0 : 8 * header.dlc) + kCrcBits;
  return kHeaderBits + free_bits + a.run.stuffed + worst_stuff(free_bits, a.run.length) +
         kFrameTrailerBits;
}

std::chrono::nanoseconds frame_duration(const CanFrame& frame,
                                        std::uint32_t bitrate_bit_s) noexcept {
  return bits_duration(exact_frame_bits(frame), bitrate_bit_s);
}

}  // namespace krhr::can
