#include "control/canopen/bring_up.hpp"

#include <gtest/gtest.h>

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
  test::FakeNetwork net{clock};
  std::vector<std::unique_ptr<FakeCanBus>>& buses = net.buses;
  std::vector<std::unique_ptr<FakeDrive>>& drives = net.drives;
  std::vector<can::CanBus*>& bus_ptrs = net.bus_ptrs;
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
    EXPECT_EQ(d.get(0x1017, 0), 10u);
    EXPECT_EQ(d.get(0x1016, 1), 0x007F0014u);  // host 127, 20 ms
    EXPECT_EQ(d.get(0x1400, 1), 0x200u + node);
    EXPECT_EQ(d.get(0x1600, 0), 2u);
    EXPECT_EQ(d.get(0x1800, 1), 0x40000180u + node);
    EXPECT_EQ(d.get(0x1800, 2), 1u);
    EXPECT_EQ(d.get(0x1A00, 1), 0x60640020u);
    EXPECT_EQ(d.get(0x1801, 1), 0x40000280u + node);
    EXPECT_EQ(d.get(0x1801, 2), 5u);
    EXPECT_EQ(d.get(0x1A01, 2), 0x60770010u);
    EXPECT_NE(d.get(0x1401, 1) & 0x80000000u, 0u) << "unused RPDO2 disabled";
    EXPECT_NE(d.get(0x1402, 1) & 0x80000000u, 0u) << "unused RPDO3 disabled";
    EXPECT_NE(d.get(0x1403, 1) & 0x80000000u, 0u) << "unused RPDO4 disabled";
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
  EXPECT_NE(e.find("reports 500"), std::string::npos) << e;
  EXPECT_NE(e.find("0.5 N m read as mN m"), std::string::npos) << e;
  EXPECT_NE(e.find("0.0005 N m read as uN m"), std::string::npos) << e;
  EXPECT_NE(e.find("expects 0.513 N m"), std::string::npos) << e;
}

TEST_F(BringUpTest, ARatedTorqueInMicroNewtonMetresNamesBothReadingsAndTheFix) {
  for (auto& d : drives)
    d->set(0x6076, 0, 4, 513'000, false);  // as parts of the EPOS4 documentation read it
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("reports 513000"), std::string::npos) << e;
  EXPECT_NE(e.find("513 N m read as mN m (CiA 402)"), std::string::npos) << e;
  EXPECT_NE(e.find("0.513 N m read as uN m"), std::string::npos) << e;
  EXPECT_NE(e.find("set drives.rated_torque_unit to \"uNm\""), std::string::npos) << e;

  config.rated_torque_unit = config::TorqueUnit::kMicroNm;
  EXPECT_NO_THROW((void)bring_up(bus_ptrs, config, clock));
  // The per-mille scaling is the same 0.513 mN m per count: the unit only says how 0x6076
  // counts, the motor is the configured one.
  for (auto& d : drives)
    d->heartbeat_every_syncs = 10;
  DriveSet set(bus_ptrs, config, clock);
  EXPECT_DOUBLE_EQ(set.units().torque_lsb_Nm(), 0.513e-3);
  // And a drive reporting mN m is now the one that is refused, with the other hint.
  drives[4]->set(0x6076, 0, 4, 513, false);
  const std::string e2 = error_of_bring_up();
  EXPECT_NE(e2.find("node 2 on can1"), std::string::npos) << e2;
  EXPECT_NE(e2.find("set drives.rated_torque_unit to \"mNm\""), std::string::npos) << e2;
}

TEST_F(BringUpTest, TheModeDisplayIsPolledUntilItShowsTheMode) {
  for (auto& d : drives)
    d->mode_display_lag_reads = 3;  // the display lags the write (as a public EPOS4 host expects)
  EXPECT_NO_THROW((void)bring_up(bus_ptrs, config, clock));
  for (auto& d : drives)
    EXPECT_EQ(d->get(0x6061, 0), 10u);
}

TEST_F(BringUpTest, AModeDisplayThatNeverFollowsIsRefusedAfterTheTimeout) {
  drives[7]->mode_display_lag_reads = 1'000'000;
  const auto start = clock.now();
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("node 2 on can2, object 0x6061:00"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 10"), std::string::npos) << e;
  EXPECT_NE(e.find("still after 500 ms"), std::string::npos) << e;
  EXPECT_GE(clock.now() - start, std::chrono::milliseconds(500));
}

TEST_F(BringUpTest, AFixedInterpolationIndexIsFineForWholeMilliseconds) {
  for (auto& d : drives)
    d->od[FakeDrive::key(0x60C2, 2)].writable = false;  // EPOS4: index -3, read-only
  config.rate_hz = 500;
  (void)bring_up(bus_ptrs, config, clock);
  for (auto& d : drives) {
    EXPECT_EQ(d->get(0x60C2, 1), 2u);
    EXPECT_EQ(d->get(0x60C2, 2), 0xFDu);
    for (const auto& w : d->writes)
      EXPECT_FALSE(w.first == 0x60C2 && w.second == 2) << "the index is not written when it fits";
  }
}

TEST_F(BringUpTest, APeriodTheDriveCannotExpressIsRefused) {
  for (auto& d : drives)
    d->od[FakeDrive::key(0x60C2, 2)].writable = false;
  config.rate_hz = 4000;  // 250 us: needs index -5
  const std::string e = error_of_bring_up();
  EXPECT_NE(e.find("node 1 on can0, object 0x60C2:02"), std::string::npos) << e;
  EXPECT_NE(e.find("needs index -5"), std::string::npos) << e;
  EXPECT_NE(e.find("keeps index -3"), std::string::npos) << e;
}

TEST_F(BringUpTest, AWritableIndexIsSetForPeriodsBelowAMillisecond) {
  config.rate_hz = 4000;
  (void)bring_up(bus_ptrs, config, clock);
  EXPECT_EQ(drives[0]->get(0x60C2, 1), 25u);
  EXPECT_EQ(drives[0]->get(0x60C2, 2), static_cast<std::uint8_t>(-5));
}

TEST_F(BringUpTest, ReservedCobIdBitsAndUnsizedAnswersAreTolerated) {
  for (auto& d : drives) {
    d->rpdo_cob_id_bit30 = true;  // RPDO bit 30 is reserved: the drive reports 1
    d->unsized_expedited = true;  // every upload without the size bit (CiA 301 allows it)
  }
  EXPECT_NO_THROW((void)bring_up(bus_ptrs, config, clock));
  EXPECT_NE(drives[0]->get(0x1402, 1) & 0x80000000u, 0u) << "RPDO3 disabled all the same";
  EXPECT_EQ(drives[0]->get(0x1400, 1) & 0x7FFu, 0x201u);
}

TEST_F(BringUpTest, TheCheckRecordsEveryFailingNodeAndBringsUpTheOthers) {
  drives[1]->boot_on_reset = false;                        // can0 node 2: silent
  drives[5]->abort_upload_of = FakeDrive::key(0x6076, 0);  // can1 node 3 aborts an SDO
  const BringUpReport report = check_bring_up(bus_ptrs, config, clock);
  EXPECT_FALSE(report.ok());
  ASSERT_EQ(report.nodes.size(), 9u);
  for (std::size_t i = 0; i < 9; ++i) {
    const NodeBringUp& n = report.nodes[i];
    if (i == 1) {
      EXPECT_FALSE(n.booted);
      EXPECT_NE(n.error.find("no boot-up"), std::string::npos) << n.error;
    } else if (i == 5) {
      EXPECT_TRUE(n.booted);
      EXPECT_FALSE(n.configured);
      EXPECT_NE(n.error.find("node 3 on can1, object 0x6076:00"), std::string::npos) << n.error;
      EXPECT_NE(n.error.find("0x08000000"), std::string::npos) << n.error;
    } else {
      EXPECT_TRUE(n.ok()) << i << ": " << n.error;
      EXPECT_EQ(drives[i]->nmt, NmtState::kOperational) << i;
    }
  }
  EXPECT_NE(drives[5]->nmt, NmtState::kOperational) << "a node that failed is not started";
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
