// PDO timing, contents, remapping, torque quantisation and encoder quantisation of the
// simulated drive, over frames.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "tests/sim/drive_test_bench.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

constexpr double kRadPerCount = 2.0 * std::numbers::pi / 16384.0;

std::int32_t i32(const can::CanFrame& f, std::size_t at) {
  return static_cast<std::int32_t>(le(f, at, 4));
}
std::int16_t i16(const can::CanFrame& f, std::size_t at) {
  return static_cast<std::int16_t>(le(f, at, 2));
}

TEST(SimDrivePdo, AppliesACommandOneSyncAfterItWasSent) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.sync();            // SYNC k
  bench.rpdo1(0x0F, 500);  // command sent after SYNC k
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0) << "not before SYNC k+1";
  bench.drain();
  bench.sync();  // SYNC k+1
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.2565);
  const auto tpdo2 = bench.drain(0x281);
  ASSERT_EQ(tpdo2.size(), 1u);
  EXPECT_EQ(i16(tpdo2[0], 2), 0) << "TPDO sampled at SYNC k+1, before the new command";
  bench.sync();
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.2565) << "held without a new RPDO";
  EXPECT_EQ(i16(bench.drain(0x281)[0], 2), 500);
}

TEST(SimDrivePdo, UsesOnlyTheLastCommandSentBetweenTwoSyncs) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.rpdo1(0x0F, 100);
  bench.rpdo1(0x0F, -300);
  bench.sync();
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), -0.1539);
}

TEST(SimDrivePdo, QuantisesTorqueToPerMilleOfRatedAndClampsAtTheCurrentLimit) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  const auto torque_for = [&](std::int16_t permille) {
    bench.rpdo1(0x0F, permille);
    bench.sync();
    return bench.drive().applied_torque_Nm();
  };
  EXPECT_DOUBLE_EQ(torque_for(1), 0.000513);
  EXPECT_DOUBLE_EQ(torque_for(-1), -0.000513);
  EXPECT_DOUBLE_EQ(torque_for(1000), 0.513);
  EXPECT_DOUBLE_EQ(torque_for(2008), 2008 * 0.000513);
  EXPECT_EQ(bench.statusword() & 0x0800, 0) << "at the limit, not beyond";
  EXPECT_DOUBLE_EQ(torque_for(3000), 2008 * 0.000513);
  EXPECT_NEAR(bench.drive().applied_torque_Nm(), 1.03, 0.001);
  EXPECT_NE(bench.statusword() & 0x0800, 0) << "internal limit active";
  EXPECT_EQ(static_cast<std::int16_t>(bench.read(0x6077)), 2008);
  EXPECT_DOUBLE_EQ(torque_for(-32768), -2008 * 0.000513);
  ASSERT_EQ(bench.write_u16(0x6072, 0, 1500), 0u);
  EXPECT_DOUBLE_EQ(torque_for(1800), 1500 * 0.000513) << "max torque 0x6072 lowers the limit";
}

TEST(SimDrivePdo, ReportsPositionAndVelocityInTpdo1) {
  DriveBench bench(quiet_config());
  bench.start();
  const double one_rpm = 2.0 * std::numbers::pi / 60.0;
  bench.drive().set_motor_state(1000.5 * kRadPerCount, 120.0 * one_rpm);
  bench.drain();
  bench.sync();
  const auto tpdo1 = bench.drain(0x181);
  ASSERT_EQ(tpdo1.size(), 1u);
  EXPECT_EQ(tpdo1[0].dlc, 8);
  EXPECT_EQ(i32(tpdo1[0], 0), 1000);
  EXPECT_EQ(i32(tpdo1[0], 4), 120) << "rpm after reset";

  ASSERT_EQ(bench.write_u32(0x60A9, 0, 0xFDB44700), 0u);
  bench.drive().set_motor_state(-2.5 * kRadPerCount, -1.0);
  bench.sync();
  const auto again = bench.drain(0x181);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(i32(again[0], 0), -3) << "floor of -2.5 counts";
  EXPECT_EQ(i32(again[0], 4), -9549) << "0.001 rpm";
}

TEST(SimDrivePdo, QuantisesTheEncoderToItsCountsPerTurn) {
  DriveBench bench(quiet_config());
  bench.start();
  for (double turns : {0.0, 0.25, 0.5, 1.0, -0.75, 3.0}) {
    bench.drive().set_motor_state(turns * 2.0 * std::numbers::pi + 0.5 * kRadPerCount, 0.0);
    bench.drain();
    bench.sync();
    EXPECT_EQ(i32(bench.drain(0x181).at(0), 0), std::lround(turns * 16384)) << turns;
  }
  bench.drive().set_motor_state(0.3 * kRadPerCount, 0.0);
  bench.sync();
  EXPECT_EQ(i32(bench.drain(0x181).at(0), 0), 0) << "less than a count: no change";
}

TEST(SimDrivePdo, AddsSmallSeededNoiseToTheVelocity) {
  SimDriveConfig config;
  config.velocity_noise_rad_s = 0.01;
  config.noise_seed = 7;
  const auto velocities = [&] {
    DriveBench bench(config);
    EXPECT_EQ(bench.write_u32(0x60A9, 0, 0xFDB44700), 0u);
    bench.start();
    bench.drive().set_motor_state(0.0, 1.0);
    std::vector<std::int32_t> v;
    for (int i = 0; i < 200; ++i) {
      bench.drain();
      bench.sync();
      v.push_back(i32(bench.drain(0x181).at(0), 4));
    }
    return v;
  };
  const auto a = velocities();
  EXPECT_EQ(a, velocities()) << "same seed, same noise";
  double sum = 0.0;
  for (auto x : a)
    sum += x;
  const double mean = sum / static_cast<double>(a.size());
  EXPECT_NEAR(mean, 9549.3, 25.0) << "sd 95 milli-rpm: the mean of 200 is within 25";
  EXPECT_GT(*std::max_element(a.begin(), a.end()) - *std::min_element(a.begin(), a.end()), 50);
}

TEST(SimDrivePdo, SendsTpdo2AtEveryNthSyncPerItsTransmissionType) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x1801, 2, 4), 0u);
  bench.start();
  bench.drain();
  int tpdo1 = 0;
  std::vector<int> tpdo2_at;
  for (int k = 1; k <= 12; ++k) {
    bench.sync();
    for (const auto& f : bench.drain()) {
      if (f.id == 0x181) ++tpdo1;
      if (f.id == 0x281) tpdo2_at.push_back(k);
    }
  }
  EXPECT_EQ(tpdo1, 12);
  EXPECT_EQ(tpdo2_at, (std::vector<int>{4, 8, 12}));
}

TEST(SimDrivePdo, HonoursARemappedTpdoAndRpdo) {
  DriveBench bench(quiet_config());
  // TPDO1: statusword + position (6 bytes) on 0x1A5.
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x80000181), 0u);
  ASSERT_EQ(bench.write_u8(0x1A00, 0, 0), 0u);
  ASSERT_EQ(bench.write_u32(0x1A00, 1, 0x60410010), 0u);
  ASSERT_EQ(bench.write_u32(0x1A00, 2, 0x60640020), 0u);
  ASSERT_EQ(bench.write_u8(0x1A00, 0, 2), 0u);
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x000001A5), 0u);
  // TPDO2 off.
  ASSERT_EQ(bench.write_u32(0x1801, 1, 0x80000281), 0u);
  // RPDO1: target torque, controlword, mode (5 bytes) on 0x215.
  ASSERT_EQ(bench.write_u32(0x1400, 1, 0x80000201), 0u);
  ASSERT_EQ(bench.write_u8(0x1600, 0, 0), 0u);
  ASSERT_EQ(bench.write_u32(0x1600, 1, 0x60710010), 0u);
  ASSERT_EQ(bench.write_u32(0x1600, 2, 0x60400010), 0u);
  ASSERT_EQ(bench.write_u32(0x1600, 3, 0x60600008), 0u);
  ASSERT_EQ(bench.write_u8(0x1600, 0, 3), 0u);
  ASSERT_EQ(bench.write_u32(0x1400, 1, 0x00000215), 0u);
  bench.controlword(0x06);
  bench.start();
  bench.drive().set_motor_state(77.5 * kRadPerCount, 0.0);

  bench.send(frame(0x201, {0x0F, 0x00, 0xE8, 0x03}));  // old identifier: ignored
  bench.send(frame(0x215, {0xE8, 0x03, 0x0F, 0x00, 10}));
  bench.drain();
  bench.sync();
  const auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].id, 0x1A5u);
  EXPECT_EQ(frames[0].dlc, 6);
  EXPECT_TRUE(matches(static_cast<std::uint16_t>(le(frames[0], 0, 2)), kReadyToSwitchOn));
  EXPECT_EQ(i32(frames[0], 2), 77);
  EXPECT_EQ(bench.read(0x6061), 10u);
  EXPECT_TRUE(matches(bench.statusword(), kOperationEnabled));
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.513);
}

TEST(SimDrivePdo, SendsAnAcyclicSynchronousTpdoOnlyWhenItsDataChanged) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x1801, 2, 0), 0u);
  bench.start();
  bench.drain();
  bench.sync();
  EXPECT_EQ(bench.drain(0x281).size(), 1u) << "first SYNC after start";
  bench.sync();
  EXPECT_TRUE(bench.drain(0x281).empty());
  bench.controlword(0x06);
  bench.drain();
  bench.sync();
  EXPECT_EQ(bench.drain(0x281).size(), 1u) << "statusword changed";
}

TEST(SimDrivePdo, SendsAnEventDrivenTpdoOnChangeAndOnItsEventTimer) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x1801, 2, 255), 0u);
  ASSERT_EQ(bench.write_u16(0x1801, 5, 50), 0u);
  bench.start();
  bench.drain();
  bench.advance(1ms);
  EXPECT_EQ(bench.drain(0x281).size(), 1u);
  bench.sync();
  EXPECT_TRUE(bench.drain(0x281).empty()) << "not synchronous";
  bench.advance(48ms);
  EXPECT_TRUE(bench.drain(0x281).empty());
  bench.advance(2ms);
  EXPECT_EQ(bench.drain(0x281).size(), 1u) << "event timer";
  bench.controlword(0x06);
  bench.advance(1ms);
  EXPECT_EQ(bench.drain(0x281).size(), 1u) << "change";
}

TEST(SimDrivePdo, AppliesAnEventDrivenRpdoAtOnce) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x1400, 2, 255), 0u);
  bench.enable_torque_mode();
  bench.rpdo1(0x0F, 200);
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.1026);
}

TEST(SimDrivePdo, ReportsAShortRpdoWithEmcy8210AndIgnoresIt) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  bench.send(frame(0x201, {0x0F, 0x00, 0xE8}));
  auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0x10, 0x82, 0x11, 0, 0, 0, 0, 0}));
  bench.sync();
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.0);
  bench.drain();
  bench.rpdo1(0x0F, 1000);
  frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0})) << "error gone";
}

TEST(SimDrivePdo, IgnoresADisabledRpdo) {
  DriveBench bench(quiet_config());
  bench.enable_torque_mode();
  ASSERT_EQ(bench.write_u32(0x1400, 1, 0x80000201), 0u);
  bench.rpdo1(0x0F, 1000);
  bench.sync();
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0);
}

TEST(SimDrivePdo, QueuesItsSynchronousTpdosItsLatencyAfterTheSyncEnded) {
  SimDriveConfig config = quiet_config();
  config.sync_response_latency = 40us;
  DriveBench bench(config);
  bench.start();
  bench.drain();
  const auto t0 = bench.bus().now();
  bench.queue(frame(0x080, {}));
  bench.settle();
  can::CanFrame f;
  std::chrono::nanoseconds at{0};
  std::vector<std::pair<std::uint32_t, std::chrono::nanoseconds>> seen;
  while (bench.port().receive_timed(f, at))
    seen.emplace_back(f.id, at - t0);
  ASSERT_EQ(seen.size(), 2u) << "TPDO1 and TPDO2 (type 1 at power-up)";
  // SYNC 51 us, latency 40 us, then the TPDO1's own bits (8 bytes of zeros at rest: 126), and
  // the TPDO2 right behind it (4 bytes: at least 47 + 32 bits).
  EXPECT_EQ(seen[0].first, 0x181u);
  EXPECT_EQ(seen[0].second, 51us + 40us + 126us);
  EXPECT_EQ(seen[1].first, 0x281u);
  EXPECT_GE(seen[1].second, seen[0].second + 79us);
}

TEST(SimDrivePdo, StaggersACyclicTpdoByItsSyncStartValueWhenTheSyncCarriesACounter) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u8(0x1801, 2, 5), 0u);  // every 5th SYNC
  ASSERT_EQ(bench.write_u8(0x1801, 6, 3), 0u);  // first at counter 3
  EXPECT_EQ(bench.read(0x1801, 0), 6u) << "sub 6 exists";
  bench.start();
  bench.drain();
  std::vector<int> tpdo2_counters;
  for (int k = 0; k < 15; ++k) {
    const auto counter = static_cast<std::uint8_t>(k % 5 + 1);
    bench.sync(counter);
    for (const auto& f : bench.drain())
      if (f.id == 0x281) tpdo2_counters.push_back(counter);
  }
  EXPECT_EQ(tpdo2_counters, (std::vector<int>{3, 3, 3}));
  // Without a counter in the SYNC the start value cannot apply: every 5th from operational.
  bench.nmt(0x80);
  bench.start();
  bench.drain();
  int without = 0;
  for (int k = 1; k <= 10; ++k) {
    bench.sync();
    for (const auto& f : bench.drain())
      if (f.id == 0x281) without += k % 5 == 0 ? 1 : 100;
  }
  EXPECT_EQ(without, 2);
}

}  // namespace
}  // namespace krhr::sim::test
