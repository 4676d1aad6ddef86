#include "control/sim/sim_drive_state_machine.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace krhr::sim {
namespace {

using S = Cia402State;

// CiA 402 state coding: (mask, value) of statusword bits 0..6.
struct Coding {
  S state;
  std::uint16_t mask;
  std::uint16_t value;
};
constexpr Coding kCodings[] = {
    {S::kNotReadyToSwitchOn, 0x004F, 0x0000},  {S::kSwitchOnDisabled, 0x004F, 0x0040},
    {S::kReadyToSwitchOn, 0x006F, 0x0021},     {S::kSwitchedOn, 0x006F, 0x0023},
    {S::kOperationEnabled, 0x006F, 0x0027},    {S::kQuickStopActive, 0x006F, 0x0007},
    {S::kFaultReactionActive, 0x004F, 0x000F}, {S::kFault, 0x004F, 0x0008},
};

TEST(Cia402StateMachine, CodesEveryStateWithExactlyOneStandardPattern) {
  for (const Coding& c : kCodings) {
    const std::uint16_t sw = statusword_state_bits(c.state);
    for (const Coding& other : kCodings) {
      const bool match = (sw & other.mask) == other.value;
      EXPECT_EQ(match, other.state == c.state)
          << "statusword 0x" << std::hex << sw << " of state " << int(c.state)
          << " vs pattern of state " << int(other.state);
    }
  }
  EXPECT_EQ(statusword_state_bits(S::kOperationEnabled) & 0x0010, 0x0010) << "voltage enabled";
  EXPECT_EQ(statusword_state_bits(S::kSwitchOnDisabled) & 0x0010, 0x0000);
}

TEST(Cia402StateMachine, DecodesTheControlwordCommands) {
  EXPECT_EQ(decode_controlword(0x0006), Cia402Command::kShutdown);
  EXPECT_EQ(decode_controlword(0x000E), Cia402Command::kShutdown);
  EXPECT_EQ(decode_controlword(0x0007), Cia402Command::kSwitchOn);
  EXPECT_EQ(decode_controlword(0x000F), Cia402Command::kEnableOperation);
  EXPECT_EQ(decode_controlword(0x0000), Cia402Command::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x000D), Cia402Command::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x0002), Cia402Command::kQuickStop);
  EXPECT_EQ(decode_controlword(0x000B), Cia402Command::kQuickStop);
  EXPECT_EQ(decode_controlword(0x008F), Cia402Command::kNone) << "bit 7 set: fault reset only";
  EXPECT_EQ(decode_controlword(0x010F), Cia402Command::kEnableOperation) << "halt bit ignored";
}

class Machine : public ::testing::Test {
 protected:
  Machine() {
    m.power_up();
    EXPECT_EQ(m.initialisation_done(), 1);
  }
  std::uint8_t cw(std::uint16_t word, std::int16_t option = 2, bool cause = false) {
    return m.apply_controlword(word, option, cause);
  }
  void to_operation_enabled() {
    ASSERT_EQ(cw(0x06), 2);
    ASSERT_EQ(cw(0x07), 3);
    ASSERT_EQ(cw(0x0F), 4);
  }
  Cia402StateMachine m;
};

TEST_F(Machine, StartsNotReadyAndIsSwitchOnDisabledAfterInitialisation) {
  Cia402StateMachine fresh;
  fresh.power_up();
  EXPECT_EQ(fresh.state(), S::kNotReadyToSwitchOn);
  EXPECT_EQ(fresh.apply_controlword(0x06, 2, false), 0) << "commands wait for initialisation";
  EXPECT_EQ(fresh.initialisation_done(), 1);
  EXPECT_EQ(fresh.state(), S::kSwitchOnDisabled);
}

TEST_F(Machine, FollowsTheBringUpSequenceAndBack) {
  EXPECT_EQ(cw(0x07), 0) << "switch on is not allowed from switch on disabled";
  EXPECT_EQ(cw(0x06), 2);
  EXPECT_EQ(m.state(), S::kReadyToSwitchOn);
  EXPECT_EQ(cw(0x07), 3);
  EXPECT_EQ(m.state(), S::kSwitchedOn);
  EXPECT_EQ(cw(0x0F), 4);
  EXPECT_EQ(m.state(), S::kOperationEnabled);
  EXPECT_EQ(cw(0x07), 5);
  EXPECT_EQ(m.state(), S::kSwitchedOn);
  EXPECT_EQ(cw(0x06), 6);
  EXPECT_EQ(m.state(), S::kReadyToSwitchOn);
  EXPECT_EQ(cw(0x00), 7);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);
}

TEST_F(Machine, EnablesOperationFromReadyToSwitchOnInOneStep) {
  ASSERT_EQ(cw(0x06), 2);
  EXPECT_EQ(cw(0x0F), 4);
  EXPECT_EQ(m.state(), S::kOperationEnabled);
}

TEST_F(Machine, LeavesOperationEnabledByShutdownDisableVoltageOrQuickStop) {
  to_operation_enabled();
  EXPECT_EQ(cw(0x06), 8);
  EXPECT_EQ(m.state(), S::kReadyToSwitchOn);
  ASSERT_EQ(cw(0x0F), 4);
  EXPECT_EQ(cw(0x00), 9);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);
  to_operation_enabled();
  EXPECT_EQ(cw(0x02), 11);
  EXPECT_EQ(m.state(), S::kQuickStopActive);
}

TEST_F(Machine, DisablesVoltageOrQuickStopsFromReadyAndSwitchedOn) {
  ASSERT_EQ(cw(0x06), 2);
  EXPECT_EQ(cw(0x02), 7);
  ASSERT_EQ(cw(0x06), 2);
  ASSERT_EQ(cw(0x07), 3);
  EXPECT_EQ(cw(0x00), 10);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);
  ASSERT_EQ(cw(0x06), 2);
  ASSERT_EQ(cw(0x07), 3);
  EXPECT_EQ(cw(0x02), 10);
}

TEST_F(Machine, EndsAQuickStopPerTheQuickStopOptionCode) {
  to_operation_enabled();
  ASSERT_EQ(cw(0x02, 2), 11);
  EXPECT_EQ(cw(0x0F, 2), 0) << "options 1..4 do not return to operation enabled";
  EXPECT_EQ(m.quick_stop_done(), 12);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);

  to_operation_enabled();
  ASSERT_EQ(cw(0x02, 6), 11);
  EXPECT_EQ(cw(0x0F, 6), 16) << "options 5..8 may resume";
  EXPECT_EQ(m.state(), S::kOperationEnabled);
  ASSERT_EQ(cw(0x02, 6), 11);
  EXPECT_EQ(cw(0x00, 6), 12);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);

  to_operation_enabled();
  EXPECT_EQ(cw(0x02, 0), 11);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled) << "option 0 disables the drive at once";
}

TEST_F(Machine, FaultsFromAnyStateAndResetsOnlyOnTheRisingEdgeWithoutACause) {
  to_operation_enabled();
  EXPECT_EQ(m.fault(), 13);
  EXPECT_EQ(m.state(), S::kFaultReactionActive);
  EXPECT_EQ(cw(0x80), 0) << "no reset during the fault reaction";
  EXPECT_EQ(m.fault(), 0);
  EXPECT_EQ(m.fault_reaction_done(), 14);
  EXPECT_EQ(m.state(), S::kFault);
  EXPECT_EQ(cw(0x80), 0) << "bit 7 was already high: no edge";
  EXPECT_EQ(cw(0x00), 0);
  EXPECT_EQ(cw(0x80, 2, true), 0) << "refused while the cause persists";
  EXPECT_EQ(cw(0x00), 0);
  EXPECT_EQ(cw(0x0F), 0) << "commands do nothing in fault";
  EXPECT_EQ(cw(0x80), 15);
  EXPECT_EQ(m.state(), S::kSwitchOnDisabled);
  EXPECT_EQ(cw(0x86), 0) << "shutdown with bit 7 still high is not decoded";
  EXPECT_EQ(cw(0x06), 2);
}

TEST_F(Machine, AppliesLocalCommandsWithoutDisturbingTheResetEdge) {
  to_operation_enabled();
  EXPECT_EQ(m.apply_local(Cia402Command::kQuickStop, 2), 11);
  EXPECT_EQ(m.state(), S::kQuickStopActive);
  EXPECT_EQ(m.apply_local(Cia402Command::kDisableVoltage, 2), 12);
}

}  // namespace
}  // namespace krhr::sim
