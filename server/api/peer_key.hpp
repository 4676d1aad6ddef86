#pragma once

#include <boost/asio/ip/address.hpp>
#include <string>

namespace krhr::server {

// The unit that per-client limits count (connections, wrong tokens): an IPv4 address (also when
// it arrives IPv4-mapped on an IPv6 socket), or the /64 prefix of an IPv6 address, since one
// IPv6 host usually owns a whole /64 and could otherwise change its address at every attempt.
// Examples: "192.0.2.7", "2001:db8:1:2::/64".
[[nodiscard]] std::string peer_key(const boost::asio::ip::address& address);

}  // namespace krhr::server
