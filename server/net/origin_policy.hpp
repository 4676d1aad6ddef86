#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace krhr::server {

// Which Host and Origin headers the server accepts (DNS rebinding and cross-site WebSocket
// hijacking protection).
struct OriginPolicy {
  std::string bind_address;                  // as given to --bind
  unsigned short port = 0;                   // the port actually listened on
  std::vector<std::string> allowed_hosts;    // extra host names (without port)
  std::vector<std::string> allowed_origins;  // extra origins, e.g. "http://robot.lab:8080"
  // Bound to all interfaces: any IP literal is a fine Host (DNS rebinding needs a name).
  bool any_ip_literal = false;
  bool tls = false;  // the page's own origin is https://Host, else http://Host
};

[[nodiscard]] bool is_loopback_address(std::string_view address) noexcept;
[[nodiscard]] bool is_wildcard_address(std::string_view address) noexcept;

// Host: the bind address or a configured name, with or without the port (which must then be
// ours); localhost, 127.0.0.1 and ::1 when bound to loopback.
[[nodiscard]] bool host_allowed(const OriginPolicy& policy, std::string_view host_header);

// Origin: absent (not a browser), the page's own origin ("http://" or with TLS "https://" +
// Host), or configured.
[[nodiscard]] bool origin_allowed(const OriginPolicy& policy, std::string_view origin_header,
                                  bool origin_present, std::string_view host_header);

}  // namespace krhr::server
