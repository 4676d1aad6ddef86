#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <type_traits>
#include <utility>
#include <variant>

#include "server/net/connection_limits.hpp"

namespace krhr::server {

namespace beast = boost::beast;

using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;

// One accepted connection: plain TCP or TLS over TCP, with its peer and its place in the
// connection limits. A session is written once against visit(), whose callable receives the
// concrete Beast stream (every alternative is an AsyncStream), so each protocol works over
// both; a new session class needs nothing else.
class ByteStream {
 public:
  ByteStream(PlainStream&& stream, ConnectionLimiter::Slot slot,
             const boost::asio::ip::tcp::endpoint& peer)
      : stream_(std::in_place_type<PlainStream>, std::move(stream)),
        slot_(std::move(slot)),
        peer_(peer) {}
  ByteStream(TlsStream&& stream, ConnectionLimiter::Slot slot,
             const boost::asio::ip::tcp::endpoint& peer)
      : stream_(std::in_place_type<TlsStream>, std::move(stream)),
        slot_(std::move(slot)),
        peer_(peer) {}

  template <typename F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), stream_);
  }
  [[nodiscard]] beast::tcp_stream& tcp() noexcept {
    return std::visit([](auto& s) -> beast::tcp_stream& { return beast::get_lowest_layer(s); },
                      stream_);
  }
  [[nodiscard]] auto get_executor() { return tcp().get_executor(); }
  [[nodiscard]] bool tls() const noexcept { return std::holds_alternative<TlsStream>(stream_); }
  [[nodiscard]] const boost::asio::ip::tcp::endpoint& peer() const noexcept { return peer_; }

 private:
  friend class WsStream;
  std::variant<PlainStream, TlsStream> stream_;
  ConnectionLimiter::Slot slot_;
  boost::asio::ip::tcp::endpoint peer_;
};

// A WebSocket over a ByteStream (which it takes over after the upgrade request).
class WsStream {
 public:
  explicit WsStream(ByteStream&& bytes)
      : ws_(std::visit(
            [](auto& s) {
              using Next = std::decay_t<decltype(s)>;
              return Variant(std::in_place_type<beast::websocket::stream<Next>>, std::move(s));
            },
            bytes.stream_)),
        slot_(std::move(bytes.slot_)),
        peer_(bytes.peer_) {}

  template <typename F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), ws_);
  }
  [[nodiscard]] beast::tcp_stream& tcp() noexcept {
    return std::visit([](auto& ws) -> beast::tcp_stream& { return beast::get_lowest_layer(ws); },
                      ws_);
  }
  [[nodiscard]] auto get_executor() { return tcp().get_executor(); }
  [[nodiscard]] bool tls() const noexcept {
    return std::holds_alternative<beast::websocket::stream<TlsStream>>(ws_);
  }
  [[nodiscard]] const boost::asio::ip::tcp::endpoint& peer() const noexcept { return peer_; }

 private:
  using Variant =
      std::variant<beast::websocket::stream<PlainStream>, beast::websocket::stream<TlsStream>>;
  Variant ws_;
  ConnectionLimiter::Slot slot_;
  boost::asio::ip::tcp::endpoint peer_;
};

}  // namespace krhr::server
