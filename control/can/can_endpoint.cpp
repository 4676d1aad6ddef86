#include "control/can/can_endpoint.hpp"

#include <charconv>
#include <stdexcept>

#include "control/can/socketcan_bus.hpp"
#include "control/can/udp_can_bus.hpp"

namespace krhr::can {
namespace {

constexpr std::string_view kUdpScheme = "udp://";
constexpr std::size_t kMaxInterfaceName = 15;  // IFNAMSIZ - 1

[[noreturn]] void refuse(std::string_view entry, std::string_view why) {
  throw std::invalid_argument("--can entry '" + std::string(entry) + "': " + std::string(why) +
                              "; allowed: " + std::string(can_endpoint_forms()));
}

std::uint16_t parse_port(std::string_view entry, std::string_view what, std::string_view text) {
  unsigned value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < 1 || value > 65535) {
    refuse(entry, std::string(what) + " '" + std::string(text) + "' is not a port 1..65535");
  }
  return static_cast<std::uint16_t>(value);
}

bool valid_host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '.' || c == '_';
}

CanEndpoint parse_udp(std::string_view entry) {
  CanEndpoint e;
  e.kind = CanEndpoint::Kind::kUdp;
  e.text = std::string(entry);
  std::string_view rest = entry.substr(kUdpScheme.size());
  const std::size_t query = rest.find('?');
  if (query == std::string_view::npos) refuse(entry, "the local port is missing (?local=LPORT)");
  const std::string_view authority = rest.substr(0, query);
  const std::string_view params = rest.substr(query + 1);

  std::string_view host;
  std::string_view port;
  if (authority.starts_with('[')) {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) refuse(entry, "an IPv6 address needs a closing ']'");
    host = authority.substr(1, close - 1);
    if (authority.substr(close + 1).size() < 2 || authority[close + 1] != ':') {
      refuse(entry, "the remote port is missing (HOST:PORT)");
    }
    port = authority.substr(close + 2);
    for (const char c : host) {
      if (!(valid_host_char(c) || c == ':' || c == '%')) refuse(entry, "bad IPv6 address");
    }
  } else {
    const std::size_t colon = authority.rfind(':');
    if (colon == std::string_view::npos) refuse(entry, "the remote port is missing (HOST:PORT)");
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
    for (const char c : host) {
      if (!valid_host_char(c)) {
        refuse(entry, "the host '" + std::string(host) +
                          "' may hold only letters, digits, '-', '.' and '_' (IPv6 in brackets)");
      }
    }
  }
  if (host.empty()) refuse(entry, "the host is missing (HOST:PORT)");
  e.host = std::string(host);
  e.port = parse_port(entry, "remote port", port);

  constexpr std::string_view kLocal = "local=";
  if (!params.starts_with(kLocal)) {
    refuse(entry, "the query must be local=LPORT, got '" + std::string(params) + "'");
  }
  const std::string_view local = params.substr(kLocal.size());
  if (local.find_first_of("&;?=") != std::string_view::npos) {
    refuse(entry, "the query takes only local=LPORT, got '" + std::string(params) + "'");
  }
  e.local_port = parse_port(entry, "local port", local);
  return e;
}

}  // namespace

std::string_view can_endpoint_forms() noexcept {
  return "a SocketCAN interface name (can0) or udp://HOST:PORT?local=LPORT (cannelloni UDP)";
}

CanEndpoint parse_can_endpoint(std::string_view entry) {
  if (entry.empty()) refuse(entry, "empty entry");
  if (entry.starts_with(kUdpScheme)) return parse_udp(entry);
  if (entry.find("://") != std::string_view::npos) refuse(entry, "unknown scheme");
  if (entry.size() > kMaxInterfaceName) {
    refuse(entry, "an interface name has at most 15 characters");
  }
  for (const char c : entry) {
    if (c == '/' || c == ':' || c == '?' || c == ' ' || c == '\t' || c == ',' ||
        static_cast<unsigned char>(c) < 0x21 || static_cast<unsigned char>(c) > 0x7E) {
      refuse(entry, "not an interface name");
    }
  }
  CanEndpoint e;
  e.kind = CanEndpoint::Kind::kSocketCan;
  e.interface = std::string(entry);
  e.text = std::string(entry);
  return e;
}

std::string bus_name_for(const CanEndpoint& endpoint, std::string_view plan_name) {
  return endpoint.kind == CanEndpoint::Kind::kSocketCan ? endpoint.interface : std::string(plan_name);
}

std::unique_ptr<CanBus> open_can_bus(const CanEndpoint& endpoint, std::string_view plan_name) {
  if (endpoint.kind == CanEndpoint::Kind::kSocketCan) {
    return std::make_unique<SocketCanBus>(endpoint.interface);
  }
  UdpEndpoint udp;
  udp.host = endpoint.host;
  udp.port = endpoint.port;
  udp.local_port = endpoint.local_port;
  return std::make_unique<UdpCanBus>(bus_name_for(endpoint, plan_name), udp);
}

}  // namespace krhr::can
