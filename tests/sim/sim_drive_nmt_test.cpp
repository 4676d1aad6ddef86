// NMT slave, boot-up, heartbeat producer and consumer of the simulated drive, over frames.
#include <gtest/gtest.h>

#include <chrono>

#include "tests/sim/drive_test_bench.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

constexpr std::uint8_t kHostId = 0x7F;  // the node id the host's heartbeat uses in these tests

can::CanFrame host_heartbeat() {
  return frame(0x700 + kHostId, {0x05});
}

TEST(SimDriveNmt, SendsItsBootUpMessageAtPowerUpAndIsPreOperational) {
  SimDriveConfig config = quiet_config();
  config.node_id = 3;
  can::VirtualBus bus({});
  can::CanBus& port = bus.open_port();
  SimDrive drive(config);
  drive.connect(bus);
  can::CanFrame f;
  EXPECT_FALSE(port.receive(f)) << "not before its last bit is on the wire";
  bus.advance_time(std::chrono::microseconds(100));
  ASSERT_TRUE(port.receive(f));
  EXPECT_EQ(f, frame(0x703, {0x00}));
  EXPECT_FALSE(port.receive(f));
  EXPECT_EQ(drive.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(drive.cia402_state(), Cia402State::kSwitchOnDisabled);
}

TEST(SimDriveNmt, SendsBootUpOnlyAfterTheConfiguredBootTime) {
  SimDriveConfig config = quiet_config();
  config.boot_time = 20ms;
  DriveBench bench(config);
  EXPECT_TRUE(bench.drain().empty());
  bench.send(bench.sdo_request(0x40, 0x1000, 0));
  EXPECT_TRUE(bench.drain().empty()) << "no SDO while initialising";
  bench.advance(15ms);
  EXPECT_TRUE(bench.drain().empty());
  bench.advance(5ms);
  const auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x701, {0x00}));
}

TEST(SimDriveNmt, ReportsEveryStateInItsHeartbeat) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u16(0x1017, 0, 10), 0u);
  const auto state_byte = [&] {
    bench.drain();
    bench.advance(10ms);
    const auto beats = bench.drain(0x701);
    EXPECT_EQ(beats.size(), 1u);
    return beats.empty() ? -1 : int{beats[0].data[0]};
  };
  EXPECT_EQ(state_byte(), 0x7F);
  bench.start();
  EXPECT_EQ(state_byte(), 0x05);
  bench.nmt(0x02);
  EXPECT_EQ(state_byte(), 0x04);
  bench.nmt(0x80);
  EXPECT_EQ(state_byte(), 0x7F);
  bench.nmt(0x01, 0);  // broadcast
  EXPECT_EQ(state_byte(), 0x05);
  bench.nmt(0x02, 2);  // another node
  EXPECT_EQ(state_byte(), 0x05);
}

TEST(SimDriveNmt, ProducesHeartbeatsAtThePeriodOf0x1017OnSimulatedTime) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u16(0x1017, 0, 100), 0u);
  bench.drain();
  for (int ms = 0; ms < 1000; ++ms)
    bench.advance(1ms);
  EXPECT_EQ(bench.drain(0x701).size(), 10u);
  bench.advance(99ms);
  EXPECT_TRUE(bench.drain(0x701).empty());
  bench.advance(1ms);
  EXPECT_EQ(bench.drain(0x701).size(), 1u);
  ASSERT_EQ(bench.write_u16(0x1017, 0, 0), 0u);
  bench.advance(1s);
  EXPECT_TRUE(bench.drain(0x701).empty()) << "0 disables the producer";
}

TEST(SimDriveNmt, SendsPdosOnlyWhenOperational) {
  DriveBench bench(quiet_config());
  bench.drain();
  bench.sync();
  EXPECT_TRUE(bench.drain().empty()) << "pre-operational";
  bench.start();
  bench.sync();
  const auto frames = bench.drain();
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].id, 0x181u);
  EXPECT_EQ(frames[1].id, 0x281u);
  bench.nmt(0x02);
  bench.sync();
  EXPECT_TRUE(bench.drain().empty()) << "stopped";
}

TEST(SimDriveNmt, ResetCommunicationRestoresOnlyTheCommunicationObjects) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u16(0x1017, 0, 50), 0u);
  ASSERT_EQ(bench.write_u8(0x1801, 2, 10), 0u);
  ASSERT_EQ(bench.write_u8(0x6060, 0, 10), 0u);
  bench.drive().set_motor_state(0.5, 0.0);
  const std::uint32_t counts_before = bench.read(0x6064);
  bench.drain();
  bench.nmt(0x82);
  EXPECT_EQ(bench.drain(), std::vector<can::CanFrame>{frame(0x701, {0x00})});
  EXPECT_EQ(bench.drive().nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(bench.read(0x1017), 0u);
  EXPECT_EQ(bench.read(0x1801, 2), 1u);
  EXPECT_EQ(bench.read(0x6060), 10u) << "application objects keep their values";
  EXPECT_EQ(bench.read(0x6064), counts_before) << "the encoder keeps counting";
}

TEST(SimDriveNmt, ResetNodeRestoresEverythingAndRestartsTheEncoderCount) {
  SimDriveConfig config = quiet_config();
  config.encoder_offset_counts = 1000;
  DriveBench bench(config);
  bench.drive().set_motor_state(0.5, 0.0);
  EXPECT_NE(bench.read(0x6064), 1000u);
  ASSERT_EQ(bench.write_u8(0x6060, 0, 10), 0u);
  bench.controlword(0x06);
  bench.drain();
  bench.nmt(0x81);
  EXPECT_EQ(bench.drain(), std::vector<can::CanFrame>{frame(0x701, {0x00})});
  EXPECT_EQ(bench.read(0x6060), 0u);
  EXPECT_EQ(bench.read(0x6064), 1000u) << "counting restarts at the offset";
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
}

class HeartbeatConsumerTest : public ::testing::Test {
 protected:
  HeartbeatConsumerTest() : bench(quiet_config()) {}
  // Watch the host (id 0x7F) with a 100 ms consumer time, given reaction, enabled torque.
  void set_up(std::int16_t reaction) {
    ASSERT_EQ(bench.write_u32(0x1016, 1, (kHostId << 16) | 100), 0u);
    ASSERT_EQ(bench.write_u16(0x6007, 0, static_cast<std::uint16_t>(reaction)), 0u);
    bench.enable_torque_mode();
    bench.send(host_heartbeat());
    bench.advance(90ms);
    bench.send(host_heartbeat());
    bench.advance(90ms);
    ASSERT_TRUE(bench.drain().empty()) << "heartbeats in time: nothing happens";
  }
  std::vector<can::CanFrame> lose_host() {
    bench.advance(11ms);
    return bench.drain();
  }
  DriveBench bench;
};

TEST_F(HeartbeatConsumerTest, StartsWatchingOnlyAfterTheFirstHeartbeat) {
  ASSERT_EQ(bench.write_u32(0x1016, 1, (kHostId << 16) | 100), 0u);
  bench.drain();
  bench.advance(1s);
  EXPECT_TRUE(bench.drain().empty());
}

TEST_F(HeartbeatConsumerTest, FaultsWithEmcy8130WhenTheReactionIsFault) {
  set_up(1);
  const auto frames = lose_host();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0], frame(0x081, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive().applied_torque_Nm(), 0.0);
  EXPECT_TRUE(matches(bench.statusword(), kFaultReactionActive));
  bench.advance(1ms);
  EXPECT_TRUE(matches(bench.statusword(), kFault));
  EXPECT_EQ(bench.read(0x603F), 0x8130u);
  EXPECT_EQ(bench.read(0x1001), 0x11u);

  bench.controlword(0x80);
  EXPECT_TRUE(matches(bench.statusword(), kFault)) << "host still silent: cause persists";
  bench.send(host_heartbeat());
  bench.controlword(0x00);
  bench.drain();
  bench.controlword(0x80);
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
  EXPECT_EQ(bench.read(0x603F), 0u);
  EXPECT_EQ(bench.read(0x1001), 0u);
}

TEST_F(HeartbeatConsumerTest, QuickStopsWhenTheReactionIsQuickStop) {
  set_up(3);
  const auto frames = lose_host();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(le(frames[0], 0, 2), 0x8130u);
  EXPECT_TRUE(matches(bench.statusword(), kQuickStopActive));
  EXPECT_NE(bench.statusword() & 0x0080, 0) << "warning bit";
  bench.advance(10ms);  // quick_stop_time
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
  bench.drain();
  bench.send(host_heartbeat());
  const auto reset = bench.drain();
  ASSERT_EQ(reset.size(), 1u);
  EXPECT_EQ(reset[0], frame(0x081, {0x00, 0x00, 0x00, 0, 0, 0, 0, 0})) << "error gone";
}

TEST_F(HeartbeatConsumerTest, DisablesVoltageWhenTheReactionIsDisableVoltage) {
  set_up(2);
  (void)lose_host();
  EXPECT_TRUE(matches(bench.statusword(), kSwitchOnDisabled));
}

TEST_F(HeartbeatConsumerTest, OnlyReportsWhenTheReactionIsNoAction) {
  set_up(0);
  const auto frames = lose_host();
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(le(frames[0], 0, 2), 0x8130u);
  EXPECT_TRUE(matches(bench.statusword(), kOperationEnabled));
  bench.advance(1s);
  EXPECT_TRUE(bench.drain().empty()) << "one EMCY per loss";
}

}  // namespace
}  // namespace krhr::sim::test
