#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>

#include "server/api/router.hpp"
#include "server/net/session_host.hpp"

namespace krhr::server {

namespace beast = boost::beast;

// One HTTP connection: reads requests one at a time (bounded header and body, a timeout per
// request), answers REST routes, static files, or hands a WebSocket upgrade of /ws to a
// WebSocketSession (of /foxglove to a FoxgloveSession) after checking Host and Origin.
// Keep-alive as the client asks.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  static constexpr std::size_t kBodyLimit = 64 * 1024;
  static constexpr std::size_t kHeaderLimit = 16 * 1024;
  static constexpr std::chrono::seconds kRequestTimeout{30};

  HttpSession(boost::asio::ip::tcp::socket&& socket, SessionHost& host);
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void handle(HttpRequest&& req);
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
  void stream_next(const std::shared_ptr<Stream>& stream);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  void do_close();

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  SessionHost& host_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  // keeps the response alive while it is written
};

}  // namespace krhr::server
