#pragma once

#include <boost/asio/ssl/context.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <chrono>
#include <memory>
#include <optional>

#include "server/net/session_host.hpp"
#include "server/net/stream.hpp"

namespace krhr::server {

// The start of a connection on a TLS port: reads the first bytes; a TLS ClientHello gets the
// handshake (bytes already read are handed to it), then an HttpSession over TLS; anything else
// an HttpSession over plain TCP, which answers nothing but redirects to https (see
// HttpSession). Detection and handshake together are bounded by kHandshakeTimeout.
class TlsDetector : public std::enable_shared_from_this<TlsDetector> {
 public:
  static constexpr std::chrono::seconds kHandshakeTimeout{10};

  TlsDetector(PlainStream&& stream, ConnectionLimiter::Slot slot,
              const boost::asio::ip::tcp::endpoint& peer,
              std::shared_ptr<boost::asio::ssl::context> context, SessionHost& host);
  void run();

 private:
  void on_detect(beast::error_code ec, bool tls);
  void on_handshake(beast::error_code ec, std::size_t bytes_used);

  PlainStream plain_;
  std::optional<TlsStream> tls_;
  ConnectionLimiter::Slot slot_;
  boost::asio::ip::tcp::endpoint peer_;
  std::shared_ptr<boost::asio::ssl::context> context_;
  SessionHost& host_;
  beast::flat_buffer buffer_;
};

}  // namespace krhr::server
