#include "server/net/origin_policy.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cctype>

namespace krhr::server {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Splits "name:port", "[v6]:port", "name" into name and port text.
void split_host(std::string_view host, std::string_view& name, std::string_view& port) {
  port = {};
  if (!host.empty() && host.front() == '[') {
    const std::size_t close = host.find(']');
    if (close == std::string_view::npos) {
      name = host;
      return;
    }
    name = host.substr(1, close - 1);
    if (close + 1 < host.size() && host[close + 1] == ':') port = host.substr(close + 2);
    return;
  }
  const std::size_t colon = host.rfind(':');
  if (colon != std::string_view::npos && host.find(':') == colon) {
    name = host.substr(0, colon);
    port = host.substr(colon + 1);
  } else {
    name = host;
  }
}

}  // namespace

bool is_loopback_address(std::string_view a) noexcept {
  return a == "127.0.0.1" || a == "::1" || a == "localhost" || a.starts_with("127.");
}

bool is_wildcard_address(std::string_view a) noexcept {
  return a == "0.0.0.0" || a == "::";
}

bool host_allowed(const OriginPolicy& policy, std::string_view host_header) {
  std::string_view name;
  std::string_view port;
  split_host(host_header, name, port);
  if (name.empty()) return false;
  if (!port.empty() && port != std::to_string(policy.port)) return false;
  const std::string n = lower(name);
  if (!is_wildcard_address(policy.bind_address) && n == lower(policy.bind_address)) return true;
  if (is_loopback_address(policy.bind_address) &&
      (n == "localhost" || n == "127.0.0.1" || n == "::1")) {
    return true;
  }
  if (policy.any_ip_literal) {
    boost::system::error_code ec;
    (void)boost::asio::ip::make_address(n, ec);
    if (!ec) return true;
  }
  return std::any_of(policy.allowed_hosts.begin(), policy.allowed_hosts.end(),
                     [&](const std::string& h) { return lower(h) == n; });
}

bool origin_allowed(const OriginPolicy& policy, std::string_view origin_header, bool origin_present,
                    std::string_view host_header) {
  if (!origin_present) return true;
  const std::string origin = lower(origin_header);
  if (origin == (policy.tls ? "https://" : "http://") + lower(host_header)) return true;
  return std::any_of(policy.allowed_origins.begin(), policy.allowed_origins.end(),
                     [&](const std::string& o) { return lower(o) == origin; });
}

}  // namespace krhr::server
