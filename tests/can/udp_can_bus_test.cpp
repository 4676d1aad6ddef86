#include "control/can/udp_can_bus.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "tests/support/can_frames.hpp"

#include "tests/can/udp_test_support.hpp"
#include "tests/support/alloc_counter.hpp"

namespace krhr::can {
namespace {

using namespace std::chrono_literals;
using test::free_udp_port;
using test::RawPeer;

UdpEndpoint loopback(std::uint16_t remote, std::uint16_t local) {
  return UdpEndpoint{"127.0.0.1", remote, local};
}

// Waits (generously: the machine may stall) until a frame arrives.
bool receive_within(CanBus& bus, CanFrame& out, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (bus.receive(out)) return true;
    (void)bus.wait_readable(50ms);
  }
  return false;
}

bool event_within(CanBus& bus, BusEvent& out, std::chrono::milliseconds limit = 10s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (bus.poll_event(out)) return true;
    (void)bus.wait_readable(50ms);
  }
  return false;
}

class UdpPair : public ::testing::Test {
 protected:
  UdpPair()
      : port_a(free_udp_port()),
        port_b(free_udp_port()),
        a("can0", loopback(port_b, port_a)),
        b("can0", loopback(port_a, port_b)) {}
  std::uint16_t port_a;
  std::uint16_t port_b;
  UdpCanBus a;
  UdpCanBus b;
};

TEST_F(UdpPair, FramesArriveUnchangedAndInOrder) {
  std::vector<CanFrame> sent;
  for (std::uint8_t i = 0; i <= 8; ++i) {
    CanFrame f;
    f.id = 0x180u + i;
    f.dlc = i;
    for (std::uint8_t k = 0; k < i; ++k)
      f.data[k] = static_cast<std::uint8_t>(i * 10 + k);
    sent.push_back(f);
  }
  CanFrame rtr;
  rtr.id = 0x705;
  rtr.rtr = true;
  sent.push_back(rtr);
  for (const CanFrame& f : sent)
    ASSERT_EQ(a.send(f), SendResult::kOk);
  for (const CanFrame& f : sent) {
    CanFrame got;
    ASSERT_TRUE(receive_within(b, got));
    EXPECT_EQ(got, f);
  }
  BusEvent e;
  EXPECT_FALSE(b.poll_event(e)) << "no sequence gap, nothing malformed";
  EXPECT_EQ(b.counters().packets_received, sent.size());
  EXPECT_EQ(a.counters().packets_sent, sent.size());
  EXPECT_EQ(b.name(), "can0");
  EXPECT_EQ(b.endpoint_text(),
            "udp://127.0.0.1:" + std::to_string(port_a) + "?local=" + std::to_string(port_b));
}

TEST_F(UdpPair, BothDirectionsWork) {
  ASSERT_EQ(a.send(krhr::test::can_frame(0x080, {})), SendResult::kOk);
  CanFrame got;
  ASSERT_TRUE(receive_within(b, got));
  ASSERT_EQ(b.send(krhr::test::can_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8})), SendResult::kOk);
  ASSERT_TRUE(receive_within(a, got));
  EXPECT_EQ(got, krhr::test::can_frame(0x181, {1, 2, 3, 4, 5, 6, 7, 8}));
}

TEST_F(UdpPair, FiltersSelectFrames) {
  const CanFilter only_tpdo1{0x180, 0x780};
  b.set_filters(std::span<const CanFilter>(&only_tpdo1, 1));
  ASSERT_EQ(a.send(krhr::test::can_frame(0x701, {0x05})), SendResult::kOk);
  ASSERT_EQ(a.send(krhr::test::can_frame(0x183, {0x01})), SendResult::kOk);
  CanFrame got;
  ASSERT_TRUE(receive_within(b, got));
  EXPECT_EQ(got.id, 0x183u) << "the heartbeat was filtered out";
}

TEST_F(UdpPair, SendAndReceiveDoNotAllocate) {
  CanFrame got;
  ASSERT_EQ(a.send(krhr::test::can_frame(0x080, {})), SendResult::kOk);  // warm-up
  ASSERT_TRUE(receive_within(b, got));
  krhr::test::AllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    (void)a.send(krhr::test::can_frame(0x201, {0x0F, 0x00, 0x10, 0x00}));
    BusEvent e;
    (void)b.poll_event(e);
    while (b.receive(got)) {
    }
    (void)b.wait_readable(0ns);
  }
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(UdpCanBus, MalformedPacketsBecomeProtocolErrorsAndDeliverNothing) {
  const std::uint16_t peer_port = free_udp_port();
  const std::uint16_t bus_port = free_udp_port();
  RawPeer peer(peer_port);
  UdpCanBus bus("can2", loopback(peer_port, bus_port));
  peer.send_to(bus_port, {0x03, 0x00, 0x00, 0x00, 0x00});  // version 3
  BusEvent e;
  ASSERT_TRUE(event_within(bus, e));
  EXPECT_EQ(e.kind, BusEventKind::kProtocolError);
  EXPECT_EQ(e.detail, static_cast<std::uint32_t>(cannelloni::DecodeError::kBadVersion));
  peer.send_to(bus_port, {0x02, 0x00, 0x01, 0x00, 0x01, 0x00, 0x00, 0x01, 0x81, 0x08, 1});
  ASSERT_TRUE(event_within(bus, e));
  EXPECT_EQ(e.detail, static_cast<std::uint32_t>(cannelloni::DecodeError::kTruncated));
  CanFrame f;
  EXPECT_FALSE(bus.receive(f));
  EXPECT_EQ(bus.counters().malformed_packets, 2u);
}

TEST(UdpCanBus, SequenceGapsAreReportedAsLostFrames) {
  const std::uint16_t peer_port = free_udp_port();
  const std::uint16_t bus_port = free_udp_port();
  RawPeer peer(peer_port);
  UdpCanBus bus("can0", loopback(peer_port, bus_port));
  peer.send_to(bus_port, {0x02, 0x00, 250, 0x00, 0x01, 0x00, 0x00, 0x07, 0x01, 0x01, 0x05});
  peer.send_to(bus_port, {0x02, 0x00, 3, 0x00, 0x01, 0x00, 0x00, 0x07, 0x01, 0x01, 0x05});
  CanFrame f;
  ASSERT_TRUE(receive_within(bus, f));
  ASSERT_TRUE(receive_within(bus, f));
  BusEvent e;
  ASSERT_TRUE(bus.poll_event(e));
  EXPECT_EQ(e.kind, BusEventKind::kRxOverflow);
  EXPECT_EQ(e.detail, 8u) << "251..255 and 0..2 are missing (modulo 256)";
  EXPECT_EQ(bus.counters().packets_missing, 8u);
}

TEST(UdpCanBus, OnlyThePeerIsHeard) {
  const std::uint16_t peer_port = free_udp_port();
  const std::uint16_t other_port = free_udp_port();
  const std::uint16_t bus_port = free_udp_port();
  RawPeer peer(peer_port);
  RawPeer stranger(other_port);
  UdpCanBus bus("can0", loopback(peer_port, bus_port));
  stranger.send_to(bus_port,
                   {0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x02, 0x81, 0x00});
  peer.send_to(bus_port, {0x02, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x07, 0x01, 0x01, 0x7F});
  CanFrame f;
  ASSERT_TRUE(receive_within(bus, f));
  EXPECT_EQ(f.id, 0x701u) << "the stranger's NMT reset was not delivered";
  EXPECT_FALSE(bus.receive(f));
}

TEST(UdpCanBus, ForwardedErrorFramesBecomeBusEvents) {
  const std::uint16_t peer_port = free_udp_port();
  const std::uint16_t bus_port = free_udp_port();
  RawPeer peer(peer_port);
  UdpCanBus bus("can0", loopback(peer_port, bus_port));
  // CAN_ERR_FLAG | CAN_ERR_BUSOFF (0x40), 8 data bytes.
  peer.send_to(bus_port, {0x02, 0x00, 0x00, 0x00, 0x01, 0x20, 0x00, 0x00, 0x40, 0x08, 0, 0, 0, 0, 0,
                          0, 0, 0});
  BusEvent e;
  ASSERT_TRUE(event_within(bus, e));
  EXPECT_EQ(e.kind, BusEventKind::kBusOff);
}

TEST(UdpCanBus, NobodyListeningIsNoAckNotAFailure) {
  const std::uint16_t silent_port = free_udp_port();
  const std::uint16_t bus_port = free_udp_port();
  UdpCanBus bus("can0", loopback(silent_port, bus_port));
  bool no_ack = false;
  for (int i = 0; i < 50 && !no_ack; ++i) {
    EXPECT_EQ(bus.send(krhr::test::can_frame(0x080, {})), SendResult::kOk);
    BusEvent e;
    while (bus.poll_event(e))
      no_ack = no_ack || e.kind == BusEventKind::kNoAck;
    (void)bus.wait_readable(10ms);
  }
  EXPECT_TRUE(no_ack);
}

TEST(UdpCanBus, ALocalPortInUseIsRefusedNamingIt) {
  const std::uint16_t remote = free_udp_port();
  const std::uint16_t local = free_udp_port();
  UdpCanBus first("can0", loopback(remote, local));
  try {
    UdpCanBus second("can1", loopback(remote, local));
    FAIL() << "bound twice";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("can1"), std::string::npos) << m;
    EXPECT_NE(m.find("local port " + std::to_string(local)), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace krhr::can
