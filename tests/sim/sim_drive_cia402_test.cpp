// The simulated drive's CiA 402 state machine, driven over frames (SDO and RPDO).
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>

#include "tests/sim/drive_test_bench.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

struct Transition {
  const char* name;
  std::vector<std::uint16_t> path;  // controlwords leading to the start state
  std::int16_t quick_stop_option;
  std::uint16_t command;
  StatePattern from;
  StatePattern to;
};

// Every controlword-driven transition of CiA 402 (2..12, 16) with the statusword patterns.
const Transition kTransitions[] = {
    {"2 shutdown", {}, 2, 0x06, kSwitchOnDisabled, kReadyToSwitchOn},
    {"3 switch on", {0x06}, 2, 0x07, kReadyToSwitchOn, kSwitchedOn},
    {"3+4 switch on and enable", {0x06}, 2, 0x0F, kReadyToSwitchOn, kOperationEnabled},
    {"4 enable operation", {0x06, 0x07}, 2, 0x0F, kSwitchedOn, kOperationEnabled},
    {"5 disable operation", {0x06, 0x07, 0x0F}, 2, 0x07, kOperationEnabled, kSwitchedOn},
    {"6 shutdown", {0x06, 0x07}, 2, 0x06, kSwitchedOn, kReadyToSwitchOn},
    {"7 disable voltage", {0x06}, 2, 0x00, kReadyToSwitchOn, kSwitchOnDisabled},
    {"7 quick stop", {0x06}, 2, 0x02, kReadyToSwitchOn, kSwitchOnDisabled},
    {"8 shutdown", {0x06, 0x07, 0x0F}, 2, 0x06, kOperationEnabled, kReadyToSwitchOn},
    {"9 disable voltage", {0x06, 0x07, 0x0F}, 2, 0x00, kOperationEnabled, kSwitchOnDisabled},
    {"10 disable voltage", {0x06, 0x07}, 2, 0x00, kSwitchedOn, kSwitchOnDisabled},
    {"10 quick stop", {0x06, 0x07}, 2, 0x02, kSwitchedOn, kSwitchOnDisabled},
    {"11 quick stop", {0x06, 0x07, 0x0F}, 2, 0x02, kOperationEnabled, kQuickStopActive},
    {"12 disable voltage", {0x06, 0x07, 0x0F, 0x02}, 6, 0x00, kQuickStopActive, kSwitchOnDisabled},
    {"16 enable operation", {0x06, 0x07, 0x0F, 0x02}, 6, 0x0F, kQuickStopActive, kOperationEnabled},
};

TEST(SimDriveCia402, PerformsEveryControlwordTransitionWithTheStandardStatuswords) {
  for (const Transition& t : kTransitions) {
    SCOPED_TRACE(t.name);
    DriveBench bench(quiet_config());
    ASSERT_EQ(bench.write_u16(0x605A, 0, static_cast<std::uint16_t>(t.quick_stop_option)), 0u);
    for (std::uint16_t cw : t.path)
      bench.controlword(cw);
    const std::uint16_t before = bench.statusword();
    EXPECT_TRUE(matches(before, t.from)) << std::hex << before;
    bench.controlword(t.command);
    const std::uint16_t after = bench.statusword();
    EXPECT_TRUE(matches(after, t.to)) << std::hex << after;
    EXPECT_NE(after & 0x0200, 0) << "remote";
  }
}

TEST(SimDriveCia402, FaultsThroughFaultReactionAndResetsOnTheRisingEdge) {
  DriveBench bench(quiet_config());
  bench.controlword(0x06);
  bench.controlword(0x0F);
  bench.drive().set_fault(InjectedFault::kOvercurrent, true);  // transition 13
  EXPECT_TRUE(matches(bench.statusword(), kFaultReactionActive));
  bench.advance(1ms);  // transition 14
  EXPECT_TRUE(matches(bench.statusword(), kFault));
  bench.drive().set_fault(InjectedFault::kOvercurrent, false);
  EXPECT_TRUE(matches(bench.statusword(), kFault)) << "latched";
  bench.controlword(0x06);
  EXPECT_TRUE(matches(bench.statusword(), kFault)) << "only a fault reset leaves fault";
  bench.controlword(0x86);
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled)) << "transition 15";
  bench.controlword(0x86);
  bench.controlword(0x06);
  EXPECT_TRUE(matches(bench.statusword(), kReadyToSwitchOn));
}

TEST(SimDriveCia402, EndsARampedQuickStopAfterTheQuickStopTime) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.controlword(0x02);
  EXPECT_TRUE(matches(bench.statusword(), kQuickStopActive));
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0);
  bench.advance(9ms);
  EXPECT_TRUE(matches(bench.statusword(), kQuickStopActive));
  bench.advance(1ms);
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
}

TEST(SimDriveCia402, DisplaysTheModeAndAppliesTorqueOnlyInCyclicSynchronousTorque) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u16(0x6071, 0, 1000), 0u);
  bench.controlword(0x06);
  bench.controlword(0x0F);
  EXPECT_EQ(bench.read(0x6061), 0u);
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0) << "no mode";
  ASSERT_EQ(bench.write_u8(0x6060, 0, 8), 0u);
  EXPECT_EQ(bench.read(0x6061), 8u);
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0) << "csp accepted, but no torque output";
  ASSERT_EQ(bench.write_u8(0x6060, 0, 10), 0u);
  EXPECT_EQ(bench.read(0x6061), 10u);
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.513);
  EXPECT_NE(bench.statusword() & 0x1000, 0) << "drive follows the command value";
  bench.controlword(0x07);
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0) << "switched on: no torque";
  EXPECT_EQ(bench.statusword() & 0x1000, 0);
}

TEST(SimDriveCia402, FollowsTheControlwordInTheRpdoAtTheNextSync) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x6060, 0, 10), 0u);
  bench.start();
  const auto status_at_sync = [&] {
    bench.drain();
    bench.sync();
    const auto tpdo2 = bench.drain(0x281);
    EXPECT_EQ(tpdo2.size(), 1u);
    return tpdo2.empty() ? std::uint16_t{0} : static_cast<std::uint16_t>(le(tpdo2[0], 0, 2));
  };
  bench.rpdo1(0x06, 0);
  EXPECT_TRUE(matches(status_at_sync(), kSwitchOnDisabled)) << "sampled before applying";
  bench.rpdo1(0x0F, 0);
  EXPECT_TRUE(matches(status_at_sync(), kReadyToSwitchOn));
  EXPECT_TRUE(matches(status_at_sync(), kOperationEnabled));
}

}  // namespace
}  // namespace krhr::sim::test
