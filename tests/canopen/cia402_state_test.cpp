#include "control/canopen/cia402_state.hpp"

#include <gtest/gtest.h>

namespace krhr::canopen {
namespace {

// Statusword patterns of the CiA 402 state coding table (x = don't care, filled with noise).
TEST(Cia402State, EveryStateDecodesFromItsStatuswordPattern) {
  EXPECT_EQ(decode_statusword(0x0000), Cia402State::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0040), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0021), Cia402State::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0023), Cia402State::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0027), Cia402State::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0007), Cia402State::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x000F), Cia402State::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0008), Cia402State::kFault);
}

TEST(Cia402State, BitsOutsideTheStateCodingAreIgnored) {
  // Voltage enabled (4), warning (7), remote (9), target reached (10), manufacturer (14, 15).
  const std::uint16_t noise = 0x0010 | 0x0080 | 0x0200 | 0x0400 | 0xC000;
  EXPECT_EQ(decode_statusword(0x0237), Cia402State::kOperationEnabled);  // EPOS-like value
  EXPECT_EQ(decode_statusword(0x0040 | noise), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0021 | noise), Cia402State::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0027 | noise), Cia402State::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0007 | noise), Cia402State::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x0008 | 0x0020 | noise), Cia402State::kFault);  // bit 5 is x
  EXPECT_EQ(decode_statusword(0x000F | 0x0020), Cia402State::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0060), Cia402State::kSwitchOnDisabled);  // bit 5 is x there too
}

TEST(Cia402State, UndefinedPatternsAreUnknown) {
  EXPECT_EQ(decode_statusword(0x0001), Cia402State::kUnknown);
  EXPECT_EQ(decode_statusword(0x0041), Cia402State::kUnknown);
  EXPECT_EQ(decode_statusword(0x0003), Cia402State::kUnknown);
}

TEST(Cia402State, EveryStateHasAName) {
  EXPECT_EQ(to_string(Cia402State::kNotReadyToSwitchOn), "not ready to switch on");
  EXPECT_EQ(to_string(Cia402State::kSwitchOnDisabled), "switch on disabled");
  EXPECT_EQ(to_string(Cia402State::kReadyToSwitchOn), "ready to switch on");
  EXPECT_EQ(to_string(Cia402State::kSwitchedOn), "switched on");
  EXPECT_EQ(to_string(Cia402State::kOperationEnabled), "operation enabled");
  EXPECT_EQ(to_string(Cia402State::kQuickStopActive), "quick stop active");
  EXPECT_EQ(to_string(Cia402State::kFaultReactionActive), "fault reaction active");
  EXPECT_EQ(to_string(Cia402State::kFault), "fault");
  EXPECT_EQ(to_string(Cia402State::kUnknown), "unknown");
}

}  // namespace
}  // namespace krhr::canopen
