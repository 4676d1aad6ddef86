#include "control/can/can_endpoint.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "tests/can/udp_test_support.hpp"

namespace krhr::can {
namespace {

std::string refusal(const std::string& entry) {
  try {
    (void)parse_can_endpoint(entry);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CanEndpoint, InterfaceNamesAreSocketCan) {
  for (const char* name : {"can0", "vcan12", "slcan0", "can-leg_1"}) {
    const CanEndpoint e = parse_can_endpoint(name);
    EXPECT_EQ(e.kind, CanEndpoint::Kind::kSocketCan) << name;
    EXPECT_EQ(e.interface, name);
    EXPECT_EQ(e.text, name);
  }
}

TEST(CanEndpoint, UdpEntriesNameHostPortAndLocalPort) {
  CanEndpoint e = parse_can_endpoint("udp://127.0.0.1:20000?local=20001");
  EXPECT_EQ(e.kind, CanEndpoint::Kind::kUdp);
  EXPECT_EQ(e.host, "127.0.0.1");
  EXPECT_EQ(e.port, 20000);
  EXPECT_EQ(e.local_port, 20001);

  e = parse_can_endpoint("udp://robot-gw.lab:1?local=65535");
  EXPECT_EQ(e.host, "robot-gw.lab");
  EXPECT_EQ(e.port, 1);
  EXPECT_EQ(e.local_port, 65535);

  e = parse_can_endpoint("udp://[::1]:3000?local=3001");
  EXPECT_EQ(e.host, "::1");
  EXPECT_EQ(e.port, 3000);
  EXPECT_EQ(e.local_port, 3001);
}

TEST(CanEndpoint, BadEntriesAreRefusedNamingTheEntryAndTheForms) {
  const char* bad[] = {
      "",
      "udp://127.0.0.1:20000",              // no local port
      "udp://127.0.0.1?local=20001",        // no remote port
      "udp://:20000?local=20001",           // no host
      "udp://127.0.0.1:0?local=20001",      // port 0
      "udp://127.0.0.1:70000?local=20001",  // port too large
      "udp://127.0.0.1:20000?local=x",
      "udp://127.0.0.1:20000?local=1&x=2",
      "udp://127.0.0.1:20000?remote=1",
      "udp://[::1?local=1",
      "udp://ho st:1?local=2",
      "tcp://127.0.0.1:1?local=2",
      "a_very_long_interface_name",
      "can0:1",
      "dev/can0",
  };
  for (const char* entry : bad) {
    const std::string message = refusal(entry);
    EXPECT_NE(message, "(accepted)") << entry;
    EXPECT_NE(message.find("'" + std::string(entry) + "'"), std::string::npos) << message;
    EXPECT_NE(message.find("udp://HOST:PORT?local=LPORT"), std::string::npos) << message;
    EXPECT_NE(message.find("interface name"), std::string::npos) << message;
  }
}

TEST(CanEndpoint, OpeningAUdpEndpointNamesTheBusAfterThePlan) {
  const std::string entry = "udp://127.0.0.1:" + std::to_string(test::free_udp_port()) +
                            "?local=" + std::to_string(test::free_udp_port());
  const auto bus = open_can_bus(parse_can_endpoint(entry), "can1");
  EXPECT_EQ(bus->name(), "can1");
}

TEST(CanEndpoint, OpeningAMissingInterfaceNamesIt) {
  try {
    (void)open_can_bus(parse_can_endpoint("nosuchcan7"), "can0");
    FAIL() << "opened";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchcan7"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace krhr::can
