#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <string>

#include "control/can/socketcan_bus.hpp"
#include "control/can/socketcan_codec.hpp"

namespace krhr::can {
namespace {

::can_frame error_frame(canid_t classes) {
  ::can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  return f;
}

std::uint32_t class_of(const BusEvent& e) {
  return e.detail & 0xFFFFu;
}
std::uint32_t byte1_of(const BusEvent& e) {
  return (e.detail >> 16) & 0xFFu;
}
std::uint32_t byte2_of(const BusEvent& e) {
  return (e.detail >> 24) & 0xFFu;
}

TEST(SocketCanCodec, ConvertsADataFrameBothWays) {
  CanFrame frame;
  frame.id = 0x181;
  frame.dlc = 6;
  frame.data = {1, 2, 3, 4, 5, 6, 0, 0};
  ::can_frame raw{};
  ASSERT_TRUE(to_linux_frame(frame, raw));
  EXPECT_EQ(raw.can_id, 0x181u);
  EXPECT_EQ(raw.len, 6u);
  EXPECT_EQ(raw.data[5], 6u);
  EXPECT_EQ(raw.data[6], 0u);
  CanFrame back;
  ASSERT_EQ(from_linux_frame(raw, back), LinuxFrameKind::kData);
  EXPECT_EQ(back, frame);
}

TEST(SocketCanCodec, CarriesTheRemoteFlagAndRequestedLength) {
  CanFrame rtr;
  rtr.id = 0x701;
  rtr.dlc = 1;
  rtr.rtr = true;
  rtr.data[0] = 0xAA;  // a remote frame has no data: not sent
  ::can_frame raw{};
  ASSERT_TRUE(to_linux_frame(rtr, raw));
  EXPECT_EQ(raw.can_id, 0x701u | CAN_RTR_FLAG);
  EXPECT_EQ(raw.len, 1u);
  EXPECT_EQ(raw.data[0], 0u);
  CanFrame back;
  ASSERT_EQ(from_linux_frame(raw, back), LinuxFrameKind::kData);
  EXPECT_TRUE(back.rtr);
  EXPECT_EQ(back.id, 0x701u);
  EXPECT_EQ(back.dlc, 1u);
  EXPECT_EQ(back.data[0], 0u);
}

TEST(SocketCanCodec, RefusesIdsAndLengthsOutsideClassicalStandardFrames) {
  ::can_frame raw{};
  raw.can_id = 0x123;
  CanFrame frame;
  frame.id = 0x800;
  EXPECT_FALSE(to_linux_frame(frame, raw));
  frame.id = 0x7FF;
  frame.dlc = 9;
  EXPECT_FALSE(to_linux_frame(frame, raw));
  EXPECT_EQ(raw.can_id, 0x123u);  // untouched

  CanFrame out;
  out.id = 0x42;
  ::can_frame in{};
  in.can_id = 0x12345678 | CAN_EFF_FLAG;
  EXPECT_EQ(from_linux_frame(in, out), LinuxFrameKind::kExtended);
  in = error_frame(CAN_ERR_BUSOFF);
  EXPECT_EQ(from_linux_frame(in, out), LinuxFrameKind::kError);
  in = ::can_frame{};
  in.can_id = 0x100;
  in.len = 12;
  EXPECT_EQ(from_linux_frame(in, out), LinuxFrameKind::kBadLength);
  EXPECT_EQ(out.id, 0x42u);  // untouched
}

TEST(SocketCanCodec, BuildsRawFiltersThatAcceptOnlyStandardIds) {
  const CanFilter filters[] = {{0x180, 0x780}, {0x081, 0x7FF}};
  const auto raw = make_raw_filters(filters);
  ASSERT_EQ(raw.size(), 2u);
  EXPECT_EQ(raw[0].can_id, 0x180u);
  EXPECT_EQ(raw[0].can_mask, 0x780u | CAN_EFF_FLAG);
  EXPECT_EQ(raw[1].can_id, 0x081u);
  EXPECT_EQ(raw[1].can_mask, 0x7FFu | CAN_EFF_FLAG);
  // The kernel's match rule, applied by hand: RTR frames pass, 29-bit frames do not.
  const auto kernel_accepts = [&](canid_t id) {
    for (const auto& f : raw) {
      if ((id & f.can_mask) == (f.can_id & f.can_mask)) return true;
    }
    return false;
  };
  EXPECT_TRUE(kernel_accepts(0x1A5));
  EXPECT_TRUE(kernel_accepts(0x1A5 | CAN_RTR_FLAG));
  EXPECT_FALSE(kernel_accepts(0x285));
  EXPECT_FALSE(kernel_accepts(0x181 | CAN_EFF_FLAG));

  const auto all = make_raw_filters({});
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].can_id, 0u);
  EXPECT_EQ(all[0].can_mask, CAN_EFF_FLAG);
}

TEST(SocketCanCodec, RejectsFiltersOutsideElevenBits) {
  const CanFilter bad[] = {{0x100, 0x7FF}, {0x800, 0x7FF}};
  try {
    (void)make_raw_filters(bad);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("filter 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2048"), std::string::npos) << e.what();
  }
}

TEST(SocketCanCodec, DecodesControllerStatesWithTheirErrorCounters) {
  ::can_frame f = error_frame(CAN_ERR_CRTL | CAN_ERR_CNT);
  f.data[1] = CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_PASSIVE;
  f.data[6] = 100;  // tx error counter
  f.data[7] = 130;  // rx error counter
  const auto decoded = decode_error_frame(f);
  const auto events = decoded.view();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, BusEventKind::kErrorWarning);
  EXPECT_EQ(events[1].kind, BusEventKind::kErrorPassive);
  EXPECT_EQ(class_of(events[1]), CAN_ERR_CRTL);
  EXPECT_EQ(byte1_of(events[1]), 0x18u);
  EXPECT_EQ(byte2_of(events[1]), 130u);

  f = error_frame(CAN_ERR_CRTL);
  f.data[1] = CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW | CAN_ERR_CRTL_ACTIVE;
  const auto decoded_more = decode_error_frame(f);
  const auto more = decoded_more.view();
  ASSERT_EQ(more.size(), 3u);
  EXPECT_EQ(more[0].kind, BusEventKind::kRxOverflow);
  EXPECT_EQ(more[1].kind, BusEventKind::kTxQueueFull);
  EXPECT_EQ(more[2].kind, BusEventKind::kBusRestarted);
  EXPECT_EQ(byte2_of(more[2]), 0u);  // no CAN_ERR_CNT: no counter
}

TEST(SocketCanCodec, DecodesBusOffAndRestart) {
  const auto off = decode_error_frame(error_frame(CAN_ERR_BUSOFF));
  auto events = off.view();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kBusOff);
  EXPECT_EQ(class_of(events[0]), CAN_ERR_BUSOFF);
  const auto restarted = decode_error_frame(error_frame(CAN_ERR_RESTARTED));
  events = restarted.view();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kBusRestarted);
}

TEST(SocketCanCodec, DecodesProtocolViolationsOnceWithTypeAndLocation) {
  ::can_frame f = error_frame(CAN_ERR_PROT | CAN_ERR_BUSERROR);
  f.data[2] = CAN_ERR_PROT_STUFF;
  f.data[3] = CAN_ERR_PROT_LOC_CRC_SEQ;
  const auto prot = decode_error_frame(f);
  auto events = prot.view();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kProtocolError);
  EXPECT_EQ(byte1_of(events[0]), static_cast<std::uint32_t>(CAN_ERR_PROT_STUFF));
  EXPECT_EQ(byte2_of(events[0]), static_cast<std::uint32_t>(CAN_ERR_PROT_LOC_CRC_SEQ));
  const auto bus_error = decode_error_frame(error_frame(CAN_ERR_BUSERROR));
  events = bus_error.view();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, BusEventKind::kProtocolError);
  EXPECT_EQ(class_of(events[0]), CAN_ERR_BUSERROR);
}

TEST(SocketCanCodec, DecodesTransceiverNoAckLostArbitrationAndTxTimeout) {
  ::can_frame f = error_frame(CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB | CAN_ERR_TRX | CAN_ERR_ACK);
  f.data[0] = 7;  // arbitration lost in bit 7
  f.data[4] = CAN_ERR_TRX_CANH_SHORT_TO_GND;
  const auto decoded = decode_error_frame(f);
  const auto events = decoded.view();
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].kind, BusEventKind::kNoAck);
  EXPECT_EQ(class_of(events[0]), CAN_ERR_TX_TIMEOUT);
  EXPECT_EQ(events[1].kind, BusEventKind::kLostArbitration);
  EXPECT_EQ(byte1_of(events[1]), 7u);
  EXPECT_EQ(events[2].kind, BusEventKind::kTransceiverError);
  EXPECT_EQ(byte1_of(events[2]), static_cast<std::uint32_t>(CAN_ERR_TRX_CANH_SHORT_TO_GND));
  EXPECT_EQ(events[3].kind, BusEventKind::kNoAck);
  EXPECT_EQ(class_of(events[3]), CAN_ERR_ACK);
}

TEST(SocketCanCodec, FindsNoEventsInADataFrame) {
  ::can_frame f{};
  f.can_id = CAN_ERR_BUSOFF;  // the class bit without CAN_ERR_FLAG is just an id
  EXPECT_EQ(decode_error_frame(f).count, 0u);
}

TEST(SocketCanCodec, CountsKernelDropsAcrossCounterWrap) {
  EXPECT_EQ(rx_overflow_delta(10, 10), 0u);
  EXPECT_EQ(rx_overflow_delta(10, 17), 7u);
  EXPECT_EQ(rx_overflow_delta(0xFFFFFFFEu, 3), 5u);
}

TEST(SocketCanCodec, ExplainsMissingKernelSupportAndMissingInterfaces) {
  const std::string no_can = describe_open_failure("can1", "socket(PF_CAN)", EAFNOSUPPORT);
  EXPECT_NE(no_can.find("'can1'"), std::string::npos) << no_can;
  EXPECT_NE(no_can.find("no SocketCAN support"), std::string::npos) << no_can;
  const std::string no_dev = describe_open_failure("can7", "if_nametoindex", ENODEV);
  EXPECT_NE(no_dev.find("'can7'"), std::string::npos) << no_dev;
  EXPECT_NE(no_dev.find("no such network interface"), std::string::npos) << no_dev;
}

TEST(SocketCanBus, OpeningAMissingInterfaceThrowsAnErrorNamingIt) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const bool kernel_has_can = probe >= 0;
  if (probe >= 0) ::close(probe);
  try {
    SocketCanBus bus("krhr_nocan9");
    FAIL() << "opened a non-existent interface";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'krhr_nocan9'"), std::string::npos) << message;
    if (kernel_has_can) {
      EXPECT_NE(message.find("no such network interface"), std::string::npos) << message;
    } else {
      EXPECT_NE(message.find("no SocketCAN support"), std::string::npos) << message;
    }
  }
}

TEST(SocketCanBus, RefusesInterfaceNamesTheKernelCannotHold) {
  EXPECT_THROW(SocketCanBus(""), std::invalid_argument);
  EXPECT_THROW(SocketCanBus("a_name_far_too_long_for_ifnamsiz"), std::invalid_argument);
}

}  // namespace
}  // namespace krhr::can
