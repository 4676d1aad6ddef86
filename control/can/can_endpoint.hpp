#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "control/can/can_bus.hpp"

namespace krhr::can {

// One entry of a `--can` list: where the frames of one bus go.
//   can0, vcan1, ...                a SocketCAN interface (SocketCanBus);
//   udp://HOST:PORT?local=LPORT     cannelloni UDP format version 2 (UdpCanBus): frames go to
//                                   HOST:PORT, frames are received on local port LPORT from
//                                   HOST:PORT only. HOST is an IPv4 address, a name, or an IPv6
//                                   address in brackets ([::1]).
struct CanEndpoint {
  enum class Kind : std::uint8_t { kSocketCan, kUdp };
  Kind kind = Kind::kSocketCan;
  std::string interface;  // kSocketCan
  std::string host;       // kUdp, without brackets
  std::uint16_t port = 0;
  std::uint16_t local_port = 0;
  std::string text;  // the entry as given
};

// The allowed forms, for messages: "an interface name (can0) or udp://HOST:PORT?local=LPORT".
[[nodiscard]] std::string_view can_endpoint_forms() noexcept;

// Throws std::invalid_argument naming the entry, what is wrong and the allowed forms.
[[nodiscard]] CanEndpoint parse_can_endpoint(std::string_view entry);

// The name the bus goes by (traces, DriveSet, messages): a SocketCAN bus its interface's, a
// tunnelled one the name of the plan's bus it serves.
[[nodiscard]] std::string bus_name_for(const CanEndpoint& endpoint, std::string_view plan_name);

// Opens the bus, named bus_name_for(endpoint, plan_name). Throws std::runtime_error naming the
// entry when it cannot be opened.
[[nodiscard]] std::unique_ptr<CanBus> open_can_bus(const CanEndpoint& endpoint,
                                                   std::string_view plan_name);

}  // namespace krhr::can
