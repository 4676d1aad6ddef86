// `krhr drives scan` and `check` (control/canopen/drive_scan, drive_check) against the simulated
// robot's drives, in simulated time.
#include <gtest/gtest.h>

#include <string>

#include "control/canopen/drive_check.hpp"
#include "control/canopen/drive_scan.hpp"
#include "control/kinematics/geometry.hpp"
#include "control/sim/simulated_robot.hpp"

namespace krhr::sim {
namespace {

class DriveTools : public ::testing::Test {
 protected:
  DriveTools() : robot(kin::default_geometry(), RobotDynamicsParams{}, drives) {}
  canopen::WaitUntil wait() {
    return [this](std::chrono::nanoseconds t) { robot.advance_to(t); };
  }
  config::DrivesConfig drives;
  SimulatedRobot robot;
};

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines) {
    if (l.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST_F(DriveTools, ScanFindsEveryDriveWithItsIdentityAndHistory) {
  robot.drive(5).raise_error(DriveError{0x4210, 0x08, {}, false});  // th_23: a warning, in 0x1003
  const canopen::ScanReport report =
      canopen::scan_drives(robot.host_buses(), drives, robot.clock());
  ASSERT_EQ(report.nodes.size(), 9u);
  EXPECT_TRUE(report.complete());
  EXPECT_TRUE(report.unexpected.empty());
  for (std::size_t j = 0; j < 9; ++j) {
    const canopen::ScannedNode& n = report.nodes[j];
    EXPECT_TRUE(n.configured);
    EXPECT_EQ(n.identity[0], 0xFBu) << "maxon";
    EXPECT_EQ(n.identity[3], j + 1) << "serial";
    EXPECT_EQ(n.device_name, "EPOS4");
    EXPECT_TRUE(n.supports_cst());
    EXPECT_EQ(n.rated_torque, 513u);
    ASSERT_TRUE(n.errors.has_value());
    EXPECT_EQ(n.errors->size(), j == 5 ? 1u : 0u);
    EXPECT_TRUE(n.problems.empty()) << n.problems.front();
  }
  EXPECT_EQ((*report.nodes[5].errors)[0] & 0xFFFFu, 0x4210u);
  const auto lines = canopen::format_scan(report, drives);
  EXPECT_TRUE(contains(lines,
                       "node 3 on can1: error history, newest first: 0x4210 excess "
                       "temperature of the device"));
  EXPECT_TRUE(contains(lines, "0x6076 = 513 on 9 configured nodes: matches"));
}

TEST_F(DriveTools, ScanNamesMissingAndUnplannedNodesAndTheOtherTorqueUnit) {
  config::DrivesConfig plan = drives;
  plan.buses[0].nodes = {1, 2};        // node 3 on can0 answers but is not planned
  plan.buses[2].nodes = {1, 2, 3, 9};  // node 9 on can2 is planned but silent
  plan.position_reference = config::PositionReference::kHoming;
  plan.rated_torque_unit = config::TorqueUnit::kMicroNm;
  const canopen::ScanReport report = canopen::scan_drives(robot.host_buses(), plan, robot.clock());
  EXPECT_FALSE(report.complete());
  ASSERT_EQ(report.missing.size(), 1u);
  EXPECT_EQ(report.missing[0].node, 9);
  EXPECT_EQ(report.missing[0].bus_name, "can2");
  ASSERT_EQ(report.unexpected.size(), 1u);
  EXPECT_EQ(report.unexpected[0].node, 3);
  const auto lines = canopen::format_scan(report, plan);
  EXPECT_TRUE(contains(lines, "configured but silent: node 9 on can2"));
  EXPECT_TRUE(contains(lines, "answered but not configured: node 3 on can0"));
  EXPECT_TRUE(contains(lines,
                       "0x6076 = 513, i.e. 0.513 N m read as mN m (CiA 402) or 0.000513 N "
                       "m read as uN m"));
  EXPECT_TRUE(contains(lines, "set drives.rated_torque_unit to \"mNm\""));
}

TEST_F(DriveTools, CheckBringsEveryDriveUpWithoutEnablingAndHandsItBack) {
  const canopen::CheckReport report =
      canopen::check_drives(robot.host_buses(), drives, robot.clock(), wait(), 200);
  EXPECT_TRUE(report.ready());
  for (std::size_t j = 0; j < 9; ++j) {
    const canopen::CheckedDrive& d = report.drives[j];
    EXPECT_TRUE(d.ready()) << j << ": " << d.problems.front();
    EXPECT_GE(d.fresh, 190u) << "TPDO1 answers SYNC in time in simulated time";
    EXPECT_EQ(d.status_updates, 40u) << "TPDO2 every 5th SYNC";
    EXPECT_EQ(robot.drive(j).cia402_state(), Cia402State::kSwitchOnDisabled) << "never enabled";
    EXPECT_EQ(robot.drive(j).nmt_state(), NmtState::kPreOperational);
  }
  EXPECT_TRUE(contains(canopen::format_check(report), "9 of 9 drives ready"));
}

TEST_F(DriveTools, CheckNamesADriveInFaultWithItsErrorCode) {
  robot.drive(2).set_fault(InjectedFault::kOvercurrent, true);  // th_13, a fault that stays
  const canopen::CheckReport report =
      canopen::check_drives(robot.host_buses(), drives, robot.clock(), wait(), 100);
  EXPECT_FALSE(report.ready());
  const canopen::CheckedDrive& d = report.drives[2];
  ASSERT_FALSE(d.ready());
  EXPECT_NE(d.problems.front().find("in CiA 402 fault (last error 0x2310 continuous overcurrent"),
            std::string::npos)
      << d.problems.front();
  for (std::size_t j = 0; j < 9; ++j) {
    if (j != 2) {
      EXPECT_TRUE(report.drives[j].ready()) << j;
    }
  }
  EXPECT_TRUE(contains(canopen::format_check(report), "8 of 9 drives ready"));
}

}  // namespace
}  // namespace krhr::sim
