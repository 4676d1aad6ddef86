#include "control/can/can_trace.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>
#include <stdexcept>
#include <string>

namespace krhr::can {
namespace {

using namespace std::chrono_literals;

CanFrame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  for (std::uint8_t b : bytes)
    f.data[f.dlc++] = b;
  return f;
}

constexpr std::chrono::nanoseconds kExampleTime = 1'700'000'000s + 123'456us;

TEST(CandumpLine, FormatsTheDesignExampleExactly) {
  const CanFrame f = frame_of(0x181, {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77});
  EXPECT_EQ(format_candump_line(kExampleTime, "can0", f),
            "(1700000000.123456) can0 181#0011223344556677");
}

TEST(CandumpLine, WritesUpperCaseHexAndPadsShortIds) {
  EXPECT_EQ(format_candump_line(kExampleTime, "can2", frame_of(0x1A, {0xDE, 0xAD, 0xbe, 0xef})),
            "(1700000000.123456) can2 01A#DEADBEEF");
  EXPECT_EQ(format_candump_line(kExampleTime, "vcan0", frame_of(0x080, {})),
            "(1700000000.123456) vcan0 080#");
}

TEST(CandumpLine, WritesRemoteFramesWithTheirRequestedLength) {
  CanFrame rtr;
  rtr.id = 0x123;
  rtr.rtr = true;
  EXPECT_EQ(format_candump_line(kExampleTime, "can0", rtr), "(1700000000.123456) can0 123#R");
  rtr.dlc = 8;
  EXPECT_EQ(format_candump_line(kExampleTime, "can0", rtr), "(1700000000.123456) can0 123#R8");
}

TEST(CandumpLine, PadsSecondsAndTruncatesToMicroseconds) {
  EXPECT_EQ(format_candump_line(1s + 1999ns, "can1", frame_of(0x7FF, {1})),
            "(0000000001.000001) can1 7FF#01");
  EXPECT_EQ(format_candump_line(-5s, "can1", frame_of(0x7FF, {})), "(0000000000.000000) can1 7FF#");
}

TEST(CandumpLine, BufferFormatRefusesWhatItCannotWrite) {
  std::array<char, 20> small{};
  EXPECT_EQ(format_candump_line(small, kExampleTime, "can0", frame_of(0x181, {1, 2})), 0u);
  std::array<char, kMaxCandumpLineLength> big{};
  EXPECT_EQ(format_candump_line(big, kExampleTime, "can 0", frame_of(0x181, {})), 0u);
  EXPECT_EQ(format_candump_line(big, kExampleTime, "", frame_of(0x181, {})), 0u);
  EXPECT_EQ(format_candump_line(big, kExampleTime, "can0", frame_of(0x800, {})), 0u);
  EXPECT_THROW((void)format_candump_line(kExampleTime, "can0", frame_of(0x800, {})),
               std::invalid_argument);
  // The longest line fits the documented bound.
  const std::string name(kMaxTraceNameLength, 'x');
  const CanFrame full = frame_of(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8});
  const auto longest = format_candump_line(big, std::chrono::nanoseconds::max(), name, full);
  EXPECT_GT(longest, 0u);
  EXPECT_LE(longest, kMaxCandumpLineLength);
}

TEST(CandumpLine, ParsesTheDesignExample) {
  const auto r = parse_candump_line("(1700000000.123456) can0 181#0011223344556677\n");
  EXPECT_EQ(r.time, kExampleTime);
  EXPECT_EQ(r.interface_name, "can0");
  EXPECT_EQ(r.frame, frame_of(0x181, {0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77}));
}

TEST(CandumpLine, ParsesWhatOtherToolsWrite) {
  // python-can and older candump: other decimals, lower case, dots between bytes, trailing fields.
  auto r = parse_candump_line("(1.5) can1 1ab#de.ad.BE.ef");
  EXPECT_EQ(r.time, 1500ms);
  EXPECT_EQ(r.frame, frame_of(0x1AB, {0xDE, 0xAD, 0xBE, 0xEF}));
  r = parse_candump_line("(1700000000.000001) can0 701#R1 R");
  EXPECT_TRUE(r.frame.rtr);
  EXPECT_EQ(r.frame.dlc, 1u);
  r = parse_candump_line("(0000000002.000000)\tcan0\t080#\r\n");
  EXPECT_EQ(r.time, 2s);
  EXPECT_EQ(r.frame, frame_of(0x080, {}));
}

TEST(CandumpLine, RejectsMalformedLinesSayingWhatIsWrong) {
  const auto message_of = [](std::string_view line) {
    try {
      (void)parse_candump_line(line);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message_of("1700000000.1 can0 181#00").find("timestamp"), std::string::npos);
  EXPECT_NE(message_of("(17x0.1) can0 181#00").find("decimal"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0").find("<id>#<data>"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 18#00").find("3 hex digits"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 9FF#00").find("above 7FF"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 12345678#00").find("29-bit"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181##1001").find("CAN FD"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#001").find("whole bytes"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#00112233445566778").find("whole bytes"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#001122334455667788").find("more than 8"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#0G").find("hexadecimal"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#R9").find("0 to 8"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#00").find("no exception"), std::string::npos);
  EXPECT_NE(message_of("(1.0) can0 181#0G").find("'(1.0) can0 181#0G'"), std::string::npos);
  // Found by fuzzing: 11 digits of seconds overflowed the nanoseconds (undefined behaviour).
  EXPECT_NE(message_of("(9700000000.123500) can1 701#BB").find("at most 9223372035"),
            std::string::npos);
  EXPECT_NE(message_of("(99999999999.0) can0 181#00").find("at most"), std::string::npos);
  EXPECT_EQ(parse_candump_line("(9223372035.999999) can0 181#00").time.count(),
            9'223'372'035'999'999'000);
}

TEST(CandumpLine, RoundTripsRandomFrames) {
  std::mt19937 rng(20240521);
  std::uniform_int_distribution<std::uint32_t> id(0, kMaxStandardId);
  std::uniform_int_distribution<int> dlc(0, 8);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::int64_t> micros(0, 4'000'000'000'000'000);
  const char* names[] = {"can0", "can1", "vcan12", "leg_3"};
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    f.id = id(rng);
    f.dlc = static_cast<std::uint8_t>(dlc(rng));
    f.rtr = i % 10 == 0;
    if (!f.rtr) {
      for (std::uint8_t k = 0; k < f.dlc; ++k)
        f.data[k] = static_cast<std::uint8_t>(byte(rng));
    }
    const std::chrono::nanoseconds t = std::chrono::microseconds(micros(rng));
    const std::string name = names[i % 4];
    const std::string line = format_candump_line(t, name, f);
    const auto back = parse_candump_line(line);
    ASSERT_EQ(back.frame, f) << line;
    ASSERT_EQ(back.time, t) << line;
    ASSERT_EQ(back.interface_name, name) << line;
    ASSERT_EQ(format_candump_line(back.time, back.interface_name, back.frame), line);
  }
}

}  // namespace
}  // namespace krhr::can
