#include "control/can/frame_timing.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace krhr::can {
namespace {

using namespace std::chrono_literals;

CanFrame make(std::uint32_t id, std::vector<std::uint8_t> data) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i)
    f.data[i] = data[i];
  return f;
}

// --- an independent model of the wire: the frame as a string of bits, the CRC as the remainder
// of a polynomial division, the stuffing by building the stuffed stream itself ----------------

std::string unstuffed(const CanFrame& f) {
  std::string bits = "0";  // SOF
  for (int b = 10; b >= 0; --b)
    bits += ((f.id >> b) & 1u) != 0 ? '1' : '0';
  bits += f.rtr ? "1" : "0";
  bits += "00";  // IDE, r0
  for (int b = 3; b >= 0; --b)
    bits += ((f.dlc >> b) & 1u) != 0 ? '1' : '0';
  if (!f.rtr) {
    for (std::uint8_t i = 0; i < f.dlc; ++i)
      for (int b = 7; b >= 0; --b)
        bits += ((f.data[i] >> b) & 1u) != 0 ? '1' : '0';
  }
  return bits;
}

// M(x) x^15 mod G(x), G = x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1 (ISO 11898-1).
std::string crc_by_division(const std::string& message) {
  const std::string g = "1100010110011001";
  std::string r = message + std::string(15, '0');
  for (std::size_t i = 0; i + 15 < r.size(); ++i) {
    if (r[i] != '1') continue;
    for (std::size_t k = 0; k < g.size(); ++k)
      r[i + k] = r[i + k] == g[k] ? '0' : '1';
  }
  return r.substr(r.size() - 15);
}

std::string stuffed_stream(const std::string& bits) {
  std::string out;
  int run = 0;
  char last = 'x';
  for (const char b : bits) {
    out += b;
    run = b == last ? run + 1 : 1;
    last = b;
    if (run == 5) {
      last = b == '0' ? '1' : '0';
      out += last;
      run = 1;
    }
  }
  return out;
}

int independent_bits(const CanFrame& f) {
  const std::string field = unstuffed(f);
  const std::string wire = stuffed_stream(field + crc_by_division(field));
  // Nowhere six equal bits in a row (a receiver would see a stuff error).
  EXPECT_EQ(wire.find("000000"), std::string::npos);
  EXPECT_EQ(wire.find("111111"), std::string::npos);
  return static_cast<int>(wire.size()) + 13;  // CRC delimiter, ACK slot + delimiter, EOF, IFS
}

TEST(FrameTiming, SyncWithoutDataTakes51BitsAs51UsAt1Mbit) {
  // SOF..DLC: 0 00010000000 0 0 0 0000, CRC 0x1C05 = 001110000000101. The 16 zeros from the
  // third identifier bit on take three stuff bits, the seven zeros of the CRC one more:
  // 19 + 15 + 4 + 13 = 51 bits (the outside review's 51 us).
  const CanFrame sync = make(0x080, {});
  EXPECT_EQ(frame_crc15(sync), 0x1C05);
  EXPECT_EQ(frame_stuff_bits(sync), 4);
  EXPECT_EQ(exact_frame_bits(sync), 51);
  EXPECT_EQ(independent_bits(sync), 51);
  EXPECT_EQ(frame_duration(sync, 1'000'000), 51us);
  EXPECT_EQ(frame_duration(sync, 500'000), 102us);
}

TEST(FrameTiming, SyncWithTheCounterByteTakesEightBitsMore) {
  // Counter 1: CRC 0x0601, four stuff bits: 19 + 8 + 15 + 4 + 13 = 59 bits.
  EXPECT_EQ(frame_crc15(make(0x080, {1})), 0x0601);
  EXPECT_EQ(exact_frame_bits(make(0x080, {1})), 59);
  for (std::uint8_t counter = 2; counter <= 5; ++counter) {
    EXPECT_EQ(exact_frame_bits(make(0x080, {counter})), 58) << int{counter};
    EXPECT_EQ(independent_bits(make(0x080, {counter})), 58) << int{counter};
  }
}

TEST(FrameTiming, EightByteTpdosTake125To126BitsWithTheirOwnPayloads) {
  // The outside review measured 125-126 us for the TPDO1s of a real run.
  const CanFrame zeros = make(0x181, {0, 0, 0, 0, 0, 0, 0, 0});
  const CanFrame ones = make(0x183, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF});
  EXPECT_EQ(exact_frame_bits(zeros), 126);
  EXPECT_EQ(frame_stuff_bits(zeros), 15);
  EXPECT_EQ(exact_frame_bits(ones), 125);
  EXPECT_EQ(independent_bits(zeros), 126);
  EXPECT_EQ(independent_bits(ones), 125);
  EXPECT_EQ(frame_duration(zeros, 1'000'000), 126us);
}

TEST(FrameTiming, AgreesWithTheIndependentModelOnRandomFrames) {
  std::mt19937 rng(12345);
  for (int i = 0; i < 3000; ++i) {
    CanFrame f;
    f.id = rng() & kMaxStandardId;
    f.dlc = static_cast<std::uint8_t>(rng() % 9);
    f.rtr = rng() % 8 == 0;
    for (auto& b : f.data)
      b = static_cast<std::uint8_t>(rng());
    if (f.rtr) f.data = {};
    ASSERT_EQ(exact_frame_bits(f), independent_bits(f)) << std::hex << f.id;
  }
}

TEST(FrameTiming, NoFrameExceedsItsWorstCaseNorTheWorstCaseExceeds55Plus10n) {
  std::mt19937 rng(777);
  // Payloads that stuff often: runs of four, and random ones.
  const std::uint8_t stuffy[] = {0x00, 0xFF, 0x0F, 0xF0, 0x87, 0x78, 0x3C, 0xC3};
  for (std::uint32_t id : {0x080u, 0x081u, 0x181u, 0x183u, 0x201u, 0x283u, 0x77Fu, 0x000u}) {
    for (std::uint8_t n = 0; n <= 8; ++n) {
      const int bound = worst_case_frame_bits(id, n);
      EXPECT_LE(bound, 55 + 10 * n) << std::hex << id << " " << int{n};
      EXPECT_GE(bound, 47 + 8 * n) << "at least the unstuffed bits";
      for (int trial = 0; trial < 400; ++trial) {
        CanFrame f;
        f.id = id;
        f.dlc = n;
        for (std::uint8_t k = 0; k < n; ++k)
          f.data[k] =
              trial % 2 == 0 ? stuffy[(trial / 2 + k) % 8] : static_cast<std::uint8_t>(rng());
        ASSERT_LE(exact_frame_bits(f), bound) << std::hex << id << " " << int{n};
      }
    }
  }
  // The krhr frames' worst cases (their headers are known, data and CRC are not).
  EXPECT_EQ(worst_case_frame_bits(0x181, 8), 132);
  EXPECT_EQ(worst_case_frame_bits(0x201, 4), 92);
  EXPECT_EQ(worst_case_frame_bits(0x202, 4), 93);
  EXPECT_EQ(worst_case_frame_bits(0x080, 0), 53);
}

TEST(FrameTiming, WorstCaseOfFreeBitsStuffsEveryFourthBitAfterTheHeadersRun) {
  // 0x555 with 8 bytes: SOF..DLC = 0 10101010101 0 0 0 1000 needs no stuff bit and ends in a
  // run of three zeros. Of the 64 + 15 free bits, two more zeros complete that run (stuff), and
  // from then on the pattern 1111 0000 ... stuffs after every four: 1 + (79 - 2) / 4 = 20.
  EXPECT_EQ(worst_case_frame_bits(0x555, 8), 19 + 79 + 20 + 13);
}

TEST(FrameTiming, DurationRoundsUpToWholeNanoseconds) {
  EXPECT_EQ(bits_duration(1, 1'000'000), 1000ns);
  EXPECT_EQ(bits_duration(1, 800'000), 1250ns);
  EXPECT_EQ(bits_duration(1, 3), 333'333'334ns);
  EXPECT_EQ(bits_duration(135, 125'000), 1'080'000ns);
}

}  // namespace
}  // namespace krhr::can
