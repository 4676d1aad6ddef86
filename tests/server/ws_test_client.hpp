#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace krhr::test {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;
using namespace std::chrono_literals;

// A WebSocket client over loopback for tests: its own io_context, every wait bounded (by 30 s
// unless said otherwise: generous, so that a loaded machine's stalls never fail a test).
class WsClient {
 public:
  explicit WsClient(unsigned short port) : port_(port), ws_(ioc_) {}

  // Opens the TCP connection and runs the handshake; returns the HTTP status (101 on success).
  int connect(const std::string& target = "/ws", std::optional<std::string> host = std::nullopt,
              std::optional<std::string> origin = std::nullopt, int receive_buffer_bytes = 0) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(net::ip::tcp::v4());
    if (receive_buffer_bytes > 0) {
      socket.set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes));
    }
    if (source_address) socket.bind({net::ip::make_address(*source_address), 0});
    beast::error_code connect_ec;
    socket.connect({net::ip::make_address("127.0.0.1"), port_}, connect_ec);
    if (connect_ec) return 0;
    ws_.set_option(websocket::stream_base::decorator(
        [o = origin, h = request_headers](websocket::request_type& req) {
          if (o) req.set(http::field::origin, *o);
          for (const auto& [name, value] : h)
            req.set(name, value);
        }));
    ws_.read_message_max(64 * 1024 * 1024);
    bool done = false;
    beast::error_code result;
    ws_.async_handshake(response_, host.value_or("127.0.0.1:" + std::to_string(port_)), target,
                        [&](beast::error_code ec) {
                          result = ec;
                          done = true;
                        });
    run_until(done, 30s);
    return static_cast<int>(response_.result_int());
  }

  // The next message as text; nothing on timeout or when the connection ended.
  std::optional<std::string> read_text(std::chrono::milliseconds timeout = 30s) {
    if (!read_pending_) {
      read_pending_ = true;
      read_done_ = false;
      buffer_.clear();
      ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t) {
        read_ec_ = ec;
        read_done_ = true;
        read_pending_ = false;
      });
    }
    if (!run_until(read_done_, timeout)) return std::nullopt;
    read_done_ = false;
    if (read_ec_) {
      closed_ = true;
      return std::nullopt;
    }
    return beast::buffers_to_string(buffer_.data());
  }

  std::optional<nlohmann::json> read_json(std::chrono::milliseconds timeout = 30s) {
    auto text = read_text(timeout);
    if (!text) return std::nullopt;
    return nlohmann::json::parse(*text);
  }

  // The next message of `type`, skipping others (states arrive all the time).
  std::optional<nlohmann::json> read_type(const std::string& type,
                                          std::chrono::milliseconds timeout = 30s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = read_json(std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if ((*m)["type"] == type) return m;
    }
    return std::nullopt;
  }

  // The ack or error answering command `id`.
  std::optional<nlohmann::json> reply_to(std::uint64_t id,
                                         std::chrono::milliseconds timeout = 30s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = read_json(std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now()));
      if (!m) return std::nullopt;
      if (((*m)["type"] == "ack" || (*m)["type"] == "error") && (*m)["id"] == id) return m;
      if ((*m)["type"] == "event") events.push_back(*m);
    }
    return std::nullopt;
  }

  void send_text(const std::string& text) { write(text, true); }
  void send_binary(const std::string& data) { write(data, false); }

  std::optional<nlohmann::json> command(std::uint64_t id, const std::string& name,
                                        nlohmann::json args = nlohmann::json::object()) {
    send_text(
        nlohmann::json{{"type", "command"}, {"id", id}, {"name", name}, {"args", args}}.dump());
    return reply_to(id);
  }

  [[nodiscard]] bool closed() const noexcept { return closed_; }
  [[nodiscard]] const websocket::response_type& response() const noexcept { return response_; }
  [[nodiscard]] websocket::close_reason close_reason() const { return ws_.reason(); }
  [[nodiscard]] beast::error_code last_error() const { return read_ec_; }
  websocket::stream<beast::tcp_stream>& stream() { return ws_; }
  net::io_context& context() { return ioc_; }

  std::vector<nlohmann::json> events;  // events seen while waiting for replies
  // Set before connect(): the local address to connect from (any of 127.0.0.0/8 on Linux),
  // and extra headers of the upgrade request.
  std::optional<std::string> source_address;
  std::vector<std::pair<std::string, std::string>> request_headers;

 private:
  bool run_until(const bool& done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      ioc_.restart();
      ioc_.run_one_for(deadline - now);
    }
    return true;
  }

  void write(const std::string& data, bool text) {
    auto copy = std::make_shared<std::string>(data);
    bool done = false;
    ws_.text(text);
    ws_.async_write(net::buffer(*copy),
                    [&done, copy](beast::error_code, std::size_t) { done = true; });
    run_until(done, 10s);
  }

  unsigned short port_;
  net::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_;
  websocket::response_type response_;
  beast::flat_buffer buffer_;
  bool read_pending_ = false;
  bool read_done_ = false;
  bool closed_ = false;
  beast::error_code read_ec_;
};

struct HttpResult {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
};

// One HTTP/1.1 request over a fresh connection.
inline HttpResult http_request(unsigned short port, http::verb method, const std::string& target,
                               const std::string& body = "",
                               const std::map<std::string, std::string>& headers = {}) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [k, v] : headers)
    req.set(k, v);
  req.body() = body;
  if (!body.empty()) req.set(http::field::content_type, "application/json");
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(16 * 1024 * 1024);
  if (method == http::verb::head) parser.skip(true);
  http::read(stream, buffer, parser);
  HttpResult out;
  const auto& res = parser.get();
  out.status = static_cast<int>(res.result_int());
  out.body = res.body();
  for (const auto& f : res)
    out.headers[std::string(f.name_string())] = std::string(f.value());
  beast::error_code ec;
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  return out;
}

}  // namespace krhr::test
