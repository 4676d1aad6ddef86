// The simulated drive's SDO server and object dictionary, over frames on a VirtualBus.
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "tests/sim/drive_test_bench.hpp"

namespace krhr::sim::test {
namespace {

using namespace std::chrono_literals;

TEST(SimDriveSdo, ReadsTheIdentityObjectByExpeditedUpload) {
  SimDriveConfig config = quiet_config();
  config.node_id = 5;
  config.product_code = 0x12345678;
  config.revision_number = 0x00020001;
  config.serial_number = 4711;
  DriveBench bench(config);
  EXPECT_EQ(bench.read(0x1018, 0), 4u);
  EXPECT_EQ(bench.read(0x1018, 1), 0x000000FBu) << "Maxon";
  EXPECT_EQ(bench.read(0x1018, 2), 0x12345678u);
  EXPECT_EQ(bench.read(0x1018, 3), 0x00020001u);
  EXPECT_EQ(bench.read(0x1018, 4), 4711u);
  EXPECT_EQ(bench.read(0x1000), 0x00020192u) << "CiA 402 servo drive";
  EXPECT_EQ(bench.read(0x6076), 513u);
}

TEST(SimDriveSdo, ReadsTheDeviceNameBySegmentedUpload) {
  DriveBench bench(quiet_config());
  const SdoReply name = bench.upload(0x1008, 0);
  ASSERT_EQ(name.abort, 0u);
  EXPECT_EQ(std::string(name.data.begin(), name.data.end()), "EPOS4");

  SimDriveConfig config = quiet_config();
  config.device_name = "EPOS4 Compact 50/5 CAN (sim)";  // 28 bytes: 4 segments
  DriveBench long_name(config);
  const SdoReply reply = long_name.upload(0x1008, 0);
  ASSERT_EQ(reply.abort, 0u);
  EXPECT_EQ(std::string(reply.data.begin(), reply.data.end()), config.device_name);
}

TEST(SimDriveSdo, AnswersAtTheNodesOwnCobIdsOnly) {
  SimDriveConfig config = quiet_config();
  config.node_id = 9;
  DriveBench bench(config);
  bench.drain();
  bench.send(frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_TRUE(bench.drain().empty());
  bench.send(frame(0x609, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  const auto answers = bench.drain();
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_EQ(answers[0].id, 0x589u);
  EXPECT_EQ(answers[0].dlc, 8);
}

TEST(SimDriveSdo, AbortsAccessesToMissingObjectsAndSubindices) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.upload(0x2000, 0).abort, 0x06020000u);
  EXPECT_EQ(bench.upload(0x1018, 7).abort, 0x06090011u);
  EXPECT_EQ(bench.upload(0x1800, 4).abort, 0x06090011u) << "TPDO comm has no sub 4";
  EXPECT_EQ(bench.write_u32(0x2000, 0, 1), 0x06020000u);
}

TEST(SimDriveSdo, AbortsWritesToReadOnlyObjects) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u32(0x1000, 0, 0), 0x06010002u);
  EXPECT_EQ(bench.write_u16(0x6041, 0, 0), 0x06010002u);
  EXPECT_EQ(bench.write_u32(0x6064, 0, 0), 0x06010002u);
  EXPECT_EQ(bench.write_u32(0x1018, 1, 0), 0x06010002u);
  EXPECT_EQ(bench.write_u32(0x6076, 0, 1000), 0x06010002u);
}

TEST(SimDriveSdo, AbortsWritesOfTheWrongLength) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u32(0x1017, 0, 100), 0x06070010u);
  EXPECT_EQ(bench.write_u8(0x6040, 0, 6), 0x06070010u);
  EXPECT_EQ(bench.write_u16(0x60A9, 0, 0), 0x06070010u);
}

TEST(SimDriveSdo, AbortsValuesOutsideTheirRangeOrNotSupported) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u8(0x6060, 0, 2), 0x06090030u) << "velocity mode not offered";
  EXPECT_EQ(bench.write_u8(0x6060, 0, 0xFF), 0x06090030u);
  EXPECT_EQ(bench.write_u32(0x60A9, 0, 0x00B40300), 0x06090030u) << "rev/s not offered";
  EXPECT_EQ(bench.write_u16(0x6007, 0, 4), 0x06090031u);
  EXPECT_EQ(bench.write_u16(0x6007, 0, 0xFFFF), 0x06090032u) << "-1";
  EXPECT_EQ(bench.write_u16(0x605A, 0, 9), 0x06090031u);
  EXPECT_EQ(bench.write_u32(0x1016, 1, 0x01000000), 0x06090031u) << "reserved bits";
  EXPECT_EQ(bench.write_u8(0x1800, 2, 241), 0x06090030u) << "reserved transmission type";
  EXPECT_EQ(bench.write_u8(0x1800, 2, 252), 0x06090030u) << "RTR-only not offered";
  EXPECT_EQ(bench.write_u8(0x1600, 0, 9), 0x06090031u);
  EXPECT_EQ(bench.read(0x6060), 0u) << "a refused write changes nothing";
}

TEST(SimDriveSdo, AcceptsValidWritesAndReadsThemBack) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u16(0x1017, 0, 100), 0u);
  EXPECT_EQ(bench.read(0x1017), 100u);
  EXPECT_EQ(bench.write_u32(0x60A9, 0, 0xFDB44700), 0u);
  EXPECT_EQ(bench.read(0x60A9), 0xFDB44700u);
  EXPECT_EQ(bench.write_u8(0x60C2, 1, 1), 0u);
  EXPECT_EQ(bench.write_u8(0x60C2, 2, 0xFD), 0x06010002u) << "index fixed at -3 (EPOS4-like)";
  EXPECT_EQ(bench.read(0x60C2, 2), 0xFDu);
  EXPECT_EQ(bench.write_u16(0x6007, 0, 3), 0u);
  EXPECT_EQ(bench.write_u8(0x6060, 0, 10), 0u);
  EXPECT_EQ(bench.read(0x6061), 10u) << "display follows the mode";
}

TEST(SimDriveSdo, DownloadsSegmentedToo) {
  DriveBench bench(quiet_config());
  can::CanFrame r = bench.exchange(bench.sdo_request(0x21, 0x1017, 0, 2));
  ASSERT_EQ(r.data[0], 0x60);
  r = bench.exchange(frame(0x601, {0x00 | (5 << 1) | 1, 0xF4, 0x01, 0, 0, 0, 0, 0}));
  EXPECT_EQ(r.data[0], 0x20);
  EXPECT_EQ(bench.read(0x1017), 500u);
}

TEST(SimDriveSdo, AbortsProtocolErrors) {
  DriveBench bench(quiet_config());
  (void)bench.exchange(bench.sdo_request(0x40, 0x1008, 0));
  can::CanFrame r = bench.exchange(frame(0x601, {0x70, 0, 0, 0, 0, 0, 0, 0}));  // toggle 1 first
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(le(r, 1, 2), 0x1008u);
  EXPECT_EQ(le(r, 4, 4), 0x05030000u);
  r = bench.exchange(frame(0x601, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(le(r, 4, 4), 0x05040001u) << "segment outside a transfer";
  r = bench.exchange(bench.sdo_request(0xA4, 0x1008, 0, 0x7F));
  EXPECT_EQ(le(r, 4, 4), 0x05040001u) << "block upload";
}

TEST(SimDriveSdo, AbortsASegmentedTransferThatTimesOut) {
  SimDriveConfig config = quiet_config();
  config.sdo_timeout = 200ms;
  config.device_name = "a name of more than seven bytes";
  DriveBench bench(config);
  (void)bench.exchange(bench.sdo_request(0x40, 0x1008, 0));
  bench.advance(150ms);
  EXPECT_TRUE(bench.drain(0x581).empty());
  bench.advance(100ms);
  const auto frames = bench.drain(0x581);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].data[0], 0x80);
  EXPECT_EQ(le(frames[0], 4, 4), 0x05040000u);
}

TEST(SimDriveSdo, RefusesMappingChangesWhileThePdoIsValid) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u8(0x1A00, 0, 0), 0x06010000u);
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x60410010), 0x06010000u);
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x80000181), 0u);
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x60410010), 0x06010000u) << "sub 0 must be 0 first";
  EXPECT_EQ(bench.write_u8(0x1A00, 0, 0), 0u);
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x60410010), 0u);
}

TEST(SimDriveSdo, RefusesMappingsOfUnsupportedObjects) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x80000181), 0u);
  ASSERT_EQ(bench.write_u8(0x1A00, 0, 0), 0u);
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x20000020), 0x06020000u) << "no such object";
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x60400010), 0x06040041u)
      << "controlword is not a TPDO object";
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x10170010), 0x06040041u) << "not mappable";
  EXPECT_EQ(bench.write_u32(0x1A00, 1, 0x60640010), 0x06040041u) << "16 bits of a 32-bit object";
  ASSERT_EQ(bench.write_u32(0x1400, 1, 0x80000201), 0u);
  ASSERT_EQ(bench.write_u8(0x1600, 0, 0), 0u);
  EXPECT_EQ(bench.write_u32(0x1600, 1, 0x60410010), 0x06040041u)
      << "statusword is not an RPDO object";
}

TEST(SimDriveSdo, RefusesAMappingLongerThanEightBytes) {
  DriveBench bench(quiet_config());
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x80000181), 0u);
  ASSERT_EQ(bench.write_u8(0x1A00, 0, 0), 0u);
  ASSERT_EQ(bench.write_u32(0x1A00, 1, 0x60640020), 0u);
  ASSERT_EQ(bench.write_u32(0x1A00, 2, 0x606C0020), 0u);
  ASSERT_EQ(bench.write_u32(0x1A00, 3, 0x60410010), 0u);
  EXPECT_EQ(bench.write_u8(0x1A00, 0, 3), 0x06040042u);
  EXPECT_EQ(bench.write_u8(0x1A00, 0, 4), 0x06040041u) << "entry 4 is empty";
  EXPECT_EQ(bench.write_u8(0x1A00, 0, 2), 0u);
}

TEST(SimDriveSdo, RefusesPdoCobIdsThatAreRestrictedOrChangedWhileValid) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x00000190), 0x06090030u) << "changed while valid";
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x20000181), 0x06090030u) << "29-bit frame";
  ASSERT_EQ(bench.write_u32(0x1800, 1, 0x80000181), 0u);
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x00000701), 0x06090030u) << "heartbeat identifier";
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x00000601), 0x06090030u) << "SDO identifier";
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x00000000), 0x06090030u) << "NMT identifier";
  EXPECT_EQ(bench.write_u16(0x1800, 3, 10), 0u) << "inhibit time while disabled";
  EXPECT_EQ(bench.write_u32(0x1800, 1, 0x00000190), 0u);
  EXPECT_EQ(bench.write_u16(0x1800, 3, 20), 0x06090030u) << "inhibit time while valid";
}

TEST(SimDriveSdo, IsSilentWhenStoppedAndAnswersInPreOperationalAndOperational) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.read(0x1000), 0x00020192u);
  bench.start();
  EXPECT_EQ(bench.read(0x1000), 0x00020192u);
  bench.nmt(0x02);
  bench.drain();
  bench.send(bench.sdo_request(0x40, 0x1000, 0));
  EXPECT_TRUE(bench.drain().empty());
  bench.nmt(0x80);
  EXPECT_EQ(bench.read(0x1000), 0x00020192u);
}

}  // namespace
}  // namespace krhr::sim::test

namespace krhr::sim::test {
namespace {

// What an EPOS4 offers at power-up (the objects krhr's bring-up and `drives scan` touch).
TEST(SimDriveEpos4Like, PowersUpWithFourRpdosAndFourTpdosValid) {
  DriveBench bench(quiet_config());
  for (std::uint16_t n = 0; n < 4; ++n) {
    EXPECT_EQ(bench.read(0x1400 + n, 1), 0x201u + 0x100u * n) << "RPDO" << n + 1;
    EXPECT_EQ(bench.read(0x1800 + n, 1), 0x181u + 0x100u * n) << "TPDO" << n + 1;
    EXPECT_GE(bench.read(0x1600 + n, 0), 1u);
    EXPECT_GE(bench.read(0x1A00 + n, 0), 1u);
  }
  EXPECT_EQ(bench.read(0x1802, 2), 255u) << "TPDO3 event-driven";
  EXPECT_EQ(bench.read(0x1802, 3), 100u) << "10 ms inhibit time";
  EXPECT_EQ(bench.read(0x60C2, 2), 0xFDu);
  EXPECT_NE(bench.read(0x6502) & (1u << 9), 0u) << "cyclic synchronous torque supported";
  EXPECT_EQ(bench.read(0x6076), 513u) << "mN m by default";
}

TEST(SimDriveEpos4Like, ReportsTheRatedTorqueInMicroNewtonMetresWhenConfigured) {
  SimDriveConfig c = quiet_config();
  c.rated_torque_in_uNm = true;
  DriveBench bench(c);
  EXPECT_EQ(bench.read(0x6076), 513'000u);
  // The torque itself is the motor's: 1 per mille is still 0.513 mN m.
  bench.enable_torque_mode();
  bench.rpdo1(0x0F, 1000);
  bench.sync();
  EXPECT_DOUBLE_EQ(bench.drive().applied_torque_Nm(), 0.513);
}

TEST(SimDriveEpos4Like, KeepsAnErrorHistoryNewestFirstUntilClearedOrResetNode) {
  DriveBench bench(quiet_config());
  EXPECT_EQ(bench.read(0x1003, 0), 0u);
  bench.drive().raise_error(DriveError{0x4210, 0x08, {}, false});
  bench.drive().clear_error();
  bench.drive().raise_error(DriveError{0x2310, 0x02, {}, false});
  EXPECT_EQ(bench.read(0x1003, 0), 2u);
  EXPECT_EQ(bench.read(0x1003, 1), 0x2310u);
  EXPECT_EQ(bench.read(0x1003, 2), 0x4210u);
  bench.nmt(0x82);  // reset communication keeps the history
  bench.drain();
  EXPECT_EQ(bench.read(0x1003, 0), 2u);
  EXPECT_EQ(bench.write_u8(0x1003, 0, 1), 0x06090031u) << "only 0 may be written";
  EXPECT_EQ(bench.write_u8(0x1003, 0, 0), 0u);
  EXPECT_EQ(bench.read(0x1003, 0), 0u);
  EXPECT_EQ(bench.read(0x1003, 1), 0u);
}

}  // namespace
}  // namespace krhr::sim::test

namespace krhr::sim::test {
namespace {

TEST(SimDriveSdo, AWritableTextTakesSegmentedDownloadsAndResetNodeRestoresIt) {
  DriveBench bench(quiet_config());
  // "th_22 leg 2" (11 bytes): initiate 0x21 with size, segments of 7 and 4 bytes.
  can::CanFrame r = bench.exchange(bench.sdo_request(0x21, 0x2F00, 0, 11));
  ASSERT_EQ(r.data[0], 0x60);
  r = bench.exchange(frame(0x601, {0x00, 't', 'h', '_', '2', '2', ' ', 'l'}));
  ASSERT_EQ(r.data[0], 0x20);
  r = bench.exchange(frame(0x601, {0x10 | (3 << 1) | 1, 'e', 'g', ' ', '2', 0, 0, 0}));
  ASSERT_EQ(r.data[0], 0x30);
  const SdoReply text = bench.upload(0x2F00, 0);
  EXPECT_EQ(std::string(text.data.begin(), text.data.end()), "th_22 leg 2");
  bench.nmt(0x81);
  bench.drain();
  EXPECT_TRUE(bench.upload(0x2F00, 0).data.empty());
}

}  // namespace
}  // namespace krhr::sim::test
