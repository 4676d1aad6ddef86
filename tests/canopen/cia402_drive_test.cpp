#include "control/canopen/cia402_drive.hpp"

#include <gtest/gtest.h>

namespace krhr::canopen {
namespace {

constexpr std::uint16_t kSwitchOnDisabled = 0x0040;
constexpr std::uint16_t kReady = 0x0021;
constexpr std::uint16_t kSwitchedOn = 0x0023;
constexpr std::uint16_t kEnabled = 0x0027;
constexpr std::uint16_t kQuickStopActive = 0x0007;
constexpr std::uint16_t kFaultReaction = 0x000F;
constexpr std::uint16_t kFault = 0x0008;

TEST(Cia402Drive, EnableStepsShutdownSwitchOnEnableOperation) {
  Cia402Drive d;
  d.enable();
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06);
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06) << "held until the drive moves";
  EXPECT_EQ(d.next_controlword(kReady), 0x07);
  EXPECT_EQ(d.next_controlword(kSwitchedOn), 0x0F);
  EXPECT_EQ(d.next_controlword(kEnabled), 0x0F);
  EXPECT_EQ(d.state(), Cia402State::kOperationEnabled);
}

TEST(Cia402Drive, DisabledDriveIsKeptShutDown) {
  Cia402Drive d;
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06);
  d.enable();
  (void)d.next_controlword(kSwitchedOn);
  d.disable();
  EXPECT_EQ(d.next_controlword(kEnabled), 0x06);  // operation enabled -> ready to switch on
  EXPECT_EQ(d.next_controlword(kReady), 0x06);
}

TEST(Cia402Drive, NotReadyToSwitchOnGetsDisableVoltage) {
  Cia402Drive d;
  d.enable();
  EXPECT_EQ(d.next_controlword(0x0000), 0x00);
}

TEST(Cia402Drive, QuickStopSendsTheQuickStopCommandAndEnableLeavesItThroughSwitchOnDisabled) {
  Cia402Drive d;
  d.enable();
  (void)d.next_controlword(kEnabled);
  d.quick_stop();
  EXPECT_EQ(d.next_controlword(kEnabled), 0x02);
  EXPECT_EQ(d.next_controlword(kQuickStopActive), 0x02);
  d.enable();
  EXPECT_EQ(d.next_controlword(kQuickStopActive), 0x00);  // disable voltage
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06);
  d.disable();
  EXPECT_EQ(d.next_controlword(kQuickStopActive), 0x00);
}

TEST(Cia402Drive, FaultDropsTheEnableRequest) {
  Cia402Drive d;
  d.enable();
  (void)d.next_controlword(kEnabled);
  EXPECT_EQ(d.next_controlword(kFaultReaction), 0x00);
  EXPECT_EQ(d.next_controlword(kFault), 0x00);
  EXPECT_EQ(d.request(), DriveRequest::kDisabled);
}

TEST(Cia402Drive, FaultResetIsARisingEdgeOfBit7HeldUntilTheFaultClears) {
  Cia402Drive d;
  d.enable();
  EXPECT_EQ(d.next_controlword(kFault), 0x00);  // bit 7 low first
  d.fault_reset();
  EXPECT_EQ(d.next_controlword(kFault), 0x80);  // rising edge
  EXPECT_EQ(d.next_controlword(kFault), 0x80);  // held while the statusword is not updated
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06);  // reset done, stays disabled
  EXPECT_FALSE(d.fault_reset_pending());
  EXPECT_EQ(d.request(), DriveRequest::kDisabled) << "no motion resumes by itself";
  d.enable();
  EXPECT_EQ(d.next_controlword(kSwitchOnDisabled), 0x06);
  EXPECT_EQ(d.next_controlword(kReady), 0x07);
  EXPECT_EQ(d.next_controlword(kSwitchedOn), 0x0F);
}

TEST(Cia402Drive, RepeatedFaultResetMakesANewEdge) {
  Cia402Drive d;
  (void)d.next_controlword(kFault);
  d.fault_reset();
  EXPECT_EQ(d.next_controlword(kFault), 0x80);
  d.fault_reset();  // the fault persisted: try again
  EXPECT_EQ(d.next_controlword(kFault), 0x00);
  EXPECT_EQ(d.next_controlword(kFault), 0x80);
}

TEST(Cia402Drive, FaultResetWaitsForTheFaultReactionToEnd) {
  Cia402Drive d;
  d.fault_reset();
  EXPECT_EQ(d.next_controlword(kFaultReaction), 0x00);
  EXPECT_TRUE(d.fault_reset_pending());
  EXPECT_EQ(d.next_controlword(kFault), 0x80);
}

}  // namespace
}  // namespace krhr::canopen
