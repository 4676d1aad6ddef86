#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>

#include "server/api/router.hpp"
#include "server/net/session_host.hpp"
#include "server/net/stream.hpp"

namespace krhr::server {

namespace beast = boost::beast;

// One HTTP connection, plain or TLS: reads requests one at a time (bounded header and body, a
// timeout per request), answers REST routes, static files, or hands a WebSocket upgrade of /ws
// to a WebSocketSession (of /foxglove to a FoxgloveSession) after checking Host and Origin.
// Keep-alive as the client asks.
//
// Every token a request presents (a write's `Authorization: Bearer`, an upgrade's token) goes
// through SessionHost::auth() with the peer's address first: while that address must wait
// after wrong guesses, a write is answered 429 and an upgrade becomes a viewer, its token
// unchecked. GET and HEAD never need the token, so theirs is not looked at.
//
// When the station serves TLS, a plain connection (TlsDetector found no TLS) is answered only
// with a redirect to https (308, or 426 for a WebSocket upgrade): nothing travels in clear.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  static constexpr std::size_t kBodyLimit = 64 * 1024;
  static constexpr std::size_t kHeaderLimit = 16 * 1024;
  static constexpr std::chrono::seconds kRequestTimeout{30};

  static constexpr std::chrono::seconds kTlsShutdownTimeout{2};

  // `already_read`: bytes the connection's start read ahead (TlsDetector).
  HttpSession(ByteStream&& stream, SessionHost& host, beast::flat_buffer&& already_read);
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void handle(HttpRequest&& req);
  [[nodiscard]] bool throttled_write(const HttpRequest& req, std::string_view path);
  void redirect_to_https(const HttpRequest& req);
  void upgrade(HttpRequest&& req);
  void upgrade_foxglove(HttpRequest&& req);
  // The Origin check of a WebSocket upgrade; false: answered 403.
  bool origin_ok(const HttpRequest& req);
  [[nodiscard]] std::string remote() const;
  void serve_static(const HttpRequest& req);
  template <class Body>
  void write(http::response<Body>&& res);
  struct Stream;
  void write_streamed(StreamedResponse&& res);
  void widen_send_buffer(std::size_t bytes);
  void restore_send_buffer();
  void stream_next(const std::shared_ptr<Stream>& stream);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  void do_close();

  ByteStream stream_;
  beast::flat_buffer buffer_;
  SessionHost& host_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  // keeps the response alive while it is written
  bool widened_ = false;            // the send buffer is a streamed response's, not our own
};

}  // namespace krhr::server
