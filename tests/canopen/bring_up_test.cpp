#include "control/canopen/bring_up.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "control/canopen/drive_set.hpp"
#include "control/canopen/verified_write.hpp"
#include "tests/canopen/fake_drive.hpp"

namespace krhr::canopen {
namespace {

using test::FakeCanBus;
using test::FakeDrive;
using test::ManualClock;

class BringUpTest : public ::testing::Test {
 protected:
  BringUpTest() {
    for (int b = 0; b < 3; ++b) {
      buses.push_back(std::make_unique<FakeCanBus>("can" + std::to_string(b), clock));
      for (std::uint8_t n = 1; n <= 3; ++n) {
        drives.push_back(std::make_unique<FakeDrive>(n));
        buses.back()->nodes.push_back(drives.back().get());
      }
      bus_ptrs.push_back(buses.back().get());
    }
  }
  std::string error_of_bring_up() {
    try {
      (void)bring_up(bus_ptrs, config, clock);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(no error)";
  }

  ManualClock clock;
  config::DrivesConfig config;
  std::vector<std::unique_ptr<FakeCanBus>> buses;
  std::vector<std::unique_ptr<FakeDrive>> drives;
  std::vector<can::CanBus*> bus_ptrs;
};

TEST_F(BringUpTest, ConfiguresEveryDriveAndStartsIt) {
  const BringUpReport report = bring_up(bus_ptrs, config, clock);
  EXPECT_FALSE(report.lines.empty());
  for (std::size_t i = 0; i < drives.size(); ++i) {
    const FakeDrive& d = *drives[i];
    const std::uint32_t node = static_cast<std::uint32_t>(i % 3 + 1);
    EXPECT_EQ(d.nmt, NmtState::kOperational) << i;
    EXPECT_EQ(d.get(0x60A9, 0), 0xFDB44700u);
    EXPECT_EQ(d.get(0x60C2, 1), 1u);     // 1 x 10^-3 s
    EXPECT_EQ(d.get(0x60C2, 2), 0xFDu);  // -3
    EXPECT_EQ(d.get(0x6060, 0), 10u);
    EXPECT_EQ(d.get(0x6007, 0), 3u);
    EXPECT_EQ(d.get(0x605A, 0), 2u);
    // Producer heartbeat 10 ms for bring-up, then off for the cyclic exchange (bus_plan.hpp).
    EXPECT_EQ(d.get(0x1017, 0), 0u);
    EXPECT_NE(std::find(d.writes.begin(), d.writes.end(),
                        std::make_pair<std::uint16_t, std::uint8_t>(0x1017, 0)),
              d.writes.end());
    EXPECT_EQ(d.get(0x1016, 1), 0x007F0014u);  // host 127, 20 ms
    EXPECT_EQ(d.get(0x1400, 1), 0x200u + node);
    EXPECT_EQ(d.get(0x1600, 0), 2u);
    EXPECT_EQ(d.get(0x1800, 1), 0x40000180u + node);
    EXPECT_EQ(d.get(0x1800, 2), 1u);
    EXPECT_EQ(d.get(0x1A00, 1), 0x60640020u);
    EXPECT_EQ(d.get(0x1801, 1), 0x40000280u + node);
    EXPECT_EQ(d.get(0x1801, 2), 5u);
    EXPECT_EQ(d.get(0x1801, 6), node) << "SYNC start value: one TPDO2 per cycle on each bus";
    EXPECT_EQ(d.get(0x1A01, 2), 0x60770010u);
    EXPECT_NE(d.get(0x1401, 1) & 0x80000000u, 0u) << "unused RPDO2 disabled";
    EXPECT_NE(d.get(0x1802, 1) & 0x80000000u, 0u) << "unused TPDO3 disabled";
    EXPECT_NE(d.get(0x1803, 1) & 0x80000000u, 0u) << "unused TPDO4 disabled";
  }
  // NMT reset communication went first, node by node.
  ASSERT_GE(buses[1]->sent.size(), 3u);
  for (std::uint8_t n = 1; n <= 3; ++n) {
    EXPECT_EQ(buses[1]->sent[n - 1].id, 0x000u);
    EXPECT_EQ(buses[1]->sent[n - 1].data[0], 0x82);
    EXPECT_EQ(buses[1]->sent[n - 1].data[1], n);
  }
}

TEST_F(BringUpTest, ThenTheDriveSetEnablesAllNineDrives) {
  (void)bring_up(bus_ptrs, config, clock);
  for (auto& d : drives)
    d->heartbeat_every_syncs = 10;
  DriveSet set(bus_ptrs, config, clock);
  std::array<double, 9> torque{};
  const auto cycle = [&] {
    const auto start = clock.now();
    set.begin_cycle();
    const CollectResult r = set.collect_feedback();
    (void)set.send_commands(torque);
    clock.advance(start + std::chrono::milliseconds(1) - clock.now());
    return r;
  };
  EXPECT_EQ(cycle(), CollectResult::kAllFresh);
  ASSERT_TRUE(set.reference_at_parking_pose());
  ASSERT_EQ(set.enable(), EnableResult::kOk);
  for (int i = 0; i < 25; ++i)
    EXPECT_NE(cycle(), CollectResult::kFault);
  for (std::size_t i = 0; i < 9; ++i)
    EXPECT_TRUE(set.feedback(i).enabled()) << i;
  torque.fill(0.1);
  (void)cycle();
  EXPECT_EQ(drives[8]->last_torque, 195);  // 0.1 N m / 0.513 mN m
}

TEST_F(BringUpTest, DriveHeartbeatsStayOnWhenConfiguredForOperation) {
  config.drive_heartbeats_in_operation = true;
  (void)bring_up(bus_ptrs, config, clock);
  for (const auto& d : drives)
    EXPECT_EQ(d->get(0x1017, 0), 10u);
}

TEST_F(BringUpTest, ASilentNodeIsNamedAfterTheBootTimeout) {
  drives[4]->boot_on_reset = false;  // can1 node 2
  const auto start = clock.now();
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("no boot-up within 2000 ms from node 2 on can1"), std::string::npos) << e;
  EXPECT_GE(clock.now() - start, std::chrono::milliseconds(2000));
}

TEST_F(BringUpTest, ANodeThatDoesNotStartIsNamed) {
  drives[8]->heartbeat_on_nmt = false;
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("no operational heartbeat"), std::string::npos) << e;
  EXPECT_NE(e.find("node 3 on can2"), std::string::npos) << e;
}

TEST_F(BringUpTest, ARatedTorqueOtherThanConfiguredIsRefused) {
  drives[0]->set(0x6076, 0, 4, 500, false);
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("node 1 on can0, object 0x6076:00"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 513"), std::string::npos) << e;
  EXPECT_NE(e.find("read back 500"), std::string::npos) << e;
}

TEST_F(BringUpTest, ADeviceThatIsNoCiA402DriveIsRefused) {
  drives[2]->set(0x1000, 0, 4, 0x00000191, false);  // CiA 401 I/O module
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("node 3 on can0, object 0x1000:00"), std::string::npos) << e;
  EXPECT_NE(e.find("CiA 402"), std::string::npos) << e;
}

TEST_F(BringUpTest, AModeTheDriveDoesNotTakeIsRefused) {
  drives[5]->od[FakeDrive::key(0x6060, 0)].sticky = true;
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("node 3 on can1, object 0x6060:00"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 10"), std::string::npos) << e;
}

TEST(InterpolationPeriod, EncodesEveryRateOfTheAllowedRange) {
  for (double rate : {250.0, 400.0, 500.0, 1000.0, 2000.0, 2500.0, 4000.0}) {
    const InterpolationPeriod ip = encode_interpolation_period(1.0 / rate);
    EXPECT_NEAR(ip.value * std::pow(10.0, ip.exponent), 1.0 / rate, 1e-12) << rate;
  }
  const InterpolationPeriod ms = encode_interpolation_period(1e-3);
  EXPECT_EQ(ms.value, 1);
  EXPECT_EQ(ms.exponent, -3);
  const InterpolationPeriod us250 = encode_interpolation_period(250e-6);
  EXPECT_EQ(us250.value, 25);  // 25 x 10^-5 s
  EXPECT_EQ(us250.exponent, -5);
  EXPECT_THROW((void)encode_interpolation_period(1.0 / 3000.0), std::invalid_argument);
}

}  // namespace
}  // namespace krhr::canopen
