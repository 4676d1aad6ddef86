#pragma once

// Loopback WebSocket and HTTP clients for tests. The Beast code lives in ws_test_client.cpp,
// compiled once into krhr_test_net: a test that includes this header does not instantiate
// Beast's WebSocket and HTTP templates itself (they made each server test a 90 s compile).

#include <boost/beast/http/field.hpp>
#include <boost/beast/http/verb.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <boost/system/error_code.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace boost::asio {}  // namespace boost::asio

namespace krhr::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;
using namespace std::chrono_literals;

// A WebSocket client over loopback for tests: its own io_context, every wait bounded.
class WsClient {
 public:
  explicit WsClient(unsigned short port);
  ~WsClient();
  WsClient(WsClient&&) noexcept;
  WsClient& operator=(WsClient&&) noexcept;

  // Opens the TCP connection and runs the handshake; returns the HTTP status (101 on success),
  // 0 when the connection was refused or no answer came.
  int connect(const std::string& target = "/ws", std::optional<std::string> host = std::nullopt,
              std::optional<std::string> origin = std::nullopt, int receive_buffer_bytes = 0);

  // The next message as text; nothing on timeout or when the connection ended.
  std::optional<std::string> read_text(std::chrono::milliseconds timeout = 30s);

  std::optional<nlohmann::json> read_json(std::chrono::milliseconds timeout = 30s);

  // The next message of `type`, skipping others (states arrive all the time).
  std::optional<nlohmann::json> read_type(const std::string& type,
                                          std::chrono::milliseconds timeout = 30s);

  // The ack or error answering command `id`.
  std::optional<nlohmann::json> reply_to(std::uint64_t id, std::chrono::milliseconds timeout = 30s);

  void send_text(const std::string& text);
  void send_binary(const std::string& data);

  std::optional<nlohmann::json> command(std::uint64_t id, const std::string& name,
                                        nlohmann::json args = nlohmann::json::object());

  // Closes the TCP socket without a WebSocket close handshake (a client that vanishes).
  void close_socket();
  // The WebSocket closing handshake with `code` (bounded wait).
  void close(websocket::close_code code = websocket::close_code::normal);

  [[nodiscard]] bool closed() const noexcept;
  // Whether the last message read was a binary one.
  [[nodiscard]] bool got_binary() const;
  // A header of the handshake's response; nothing when it was absent.
  [[nodiscard]] std::optional<std::string> response_header(http::field name) const;
  [[nodiscard]] websocket::close_reason close_reason() const;
  [[nodiscard]] boost::system::error_code last_error() const;

  std::vector<nlohmann::json> events;  // events seen while waiting for replies
  // Set before connect(): the local address to connect from (any of 127.0.0.0/8 on Linux),
  // and extra headers of the upgrade request (a subprotocol, say).
  std::optional<std::string> source_address;
  std::vector<std::pair<std::string, std::string>> request_headers;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct HttpResult {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
};

// One HTTP/1.1 request over a fresh connection.
HttpResult http_request(unsigned short port, http::verb method, const std::string& target,
                        const std::string& body = "",
                        const std::map<std::string, std::string>& headers = {});

}  // namespace krhr::test
