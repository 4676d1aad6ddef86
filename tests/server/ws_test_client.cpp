#include "tests/server/ws_test_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace krhr::test {

struct WsClient::Impl {
  explicit Impl(unsigned short p) : port(p), ws(ioc) {}

  bool run_until(const bool& done, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) return false;
      ioc.restart();
      ioc.run_one_for(deadline - now);
    }
    return true;
  }

  void write(const std::string& data, bool text) {
    auto copy = std::make_shared<std::string>(data);
    bool done = false;
    ws.text(text);
    ws.async_write(net::buffer(*copy),
                   [&done, copy](beast::error_code, std::size_t) { done = true; });
    run_until(done, 10s);
  }

  unsigned short port;
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws;
  websocket::response_type response;
  beast::flat_buffer buffer;
  bool read_pending = false;
  bool read_done = false;
  bool closed = false;
  beast::error_code read_ec;
};

WsClient::WsClient(unsigned short port) : impl_(std::make_unique<Impl>(port)) {}
WsClient::~WsClient() = default;
WsClient::WsClient(WsClient&&) noexcept = default;
WsClient& WsClient::operator=(WsClient&&) noexcept = default;

int WsClient::connect(const std::string& target, std::optional<std::string> host,
                      std::optional<std::string> origin, int receive_buffer_bytes) {
  Impl& c = *impl_;
  auto& socket = beast::get_lowest_layer(c.ws).socket();
  socket.open(net::ip::tcp::v4());
  if (receive_buffer_bytes > 0) {
    socket.set_option(net::socket_base::receive_buffer_size(receive_buffer_bytes));
  }
  if (source_address) socket.bind({net::ip::make_address(*source_address), 0});
  beast::error_code connect_ec;
  socket.connect({net::ip::make_address("127.0.0.1"), c.port}, connect_ec);
  if (connect_ec) return 0;
  c.ws.set_option(websocket::stream_base::decorator(
      [o = std::move(origin), h = request_headers](websocket::request_type& req) {
        if (o) req.set(http::field::origin, *o);
        for (const auto& [name, value] : h)
          req.set(name, value);
      }));
  c.ws.read_message_max(64 * 1024 * 1024);
  bool done = false;
  beast::error_code result;
  c.ws.async_handshake(c.response, host.value_or("127.0.0.1:" + std::to_string(c.port)), target,
                       [&](beast::error_code ec) {
                         result = ec;
                         done = true;
                       });
  c.run_until(done, 30s);
  return static_cast<int>(c.response.result_int());
}

std::optional<std::string> WsClient::read_text(std::chrono::milliseconds timeout) {
  Impl& c = *impl_;
  if (!c.read_pending) {
    c.read_pending = true;
    c.read_done = false;
    c.buffer.clear();
    c.ws.async_read(c.buffer, [&c](beast::error_code ec, std::size_t) {
      c.read_ec = ec;
      c.read_done = true;
      c.read_pending = false;
    });
  }
  if (!c.run_until(c.read_done, timeout)) return std::nullopt;
  c.read_done = false;
  if (c.read_ec) {
    c.closed = true;
    return std::nullopt;
  }
  return beast::buffers_to_string(c.buffer.data());
}

std::optional<nlohmann::json> WsClient::read_json(std::chrono::milliseconds timeout) {
  auto text = read_text(timeout);
  if (!text) return std::nullopt;
  return nlohmann::json::parse(*text);
}

std::optional<nlohmann::json> WsClient::read_type(const std::string& type,
                                                  std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = read_json(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!m) return std::nullopt;
    if ((*m)["type"] == type) return m;
  }
  return std::nullopt;
}

std::optional<nlohmann::json> WsClient::reply_to(std::uint64_t id,
                                                 std::chrono::milliseconds timeout) {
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

void WsClient::send_text(const std::string& text) {
  impl_->write(text, true);
}

void WsClient::send_binary(const std::string& data) {
  impl_->write(data, false);
}

std::optional<nlohmann::json> WsClient::command(std::uint64_t id, const std::string& name,
                                                nlohmann::json args) {
  send_text(nlohmann::json{{"type", "command"}, {"id", id}, {"name", name}, {"args", args}}.dump());
  return reply_to(id);
}

void WsClient::close_socket() {
  beast::error_code ec;
  beast::get_lowest_layer(impl_->ws).socket().close(ec);
}

void WsClient::close(websocket::close_code code) {
  Impl& c = *impl_;
  bool done = false;
  c.ws.async_close(code, [&done](beast::error_code) { done = true; });
  c.run_until(done, 5s);
  c.closed = true;
}

bool WsClient::closed() const noexcept {
  return impl_->closed;
}

bool WsClient::got_binary() const {
  return impl_->ws.got_binary();
}

std::optional<std::string> WsClient::response_header(http::field name) const {
  const auto it = impl_->response.find(name);
  if (it == impl_->response.end()) return std::nullopt;
  return std::string(it->value());
}

websocket::close_reason WsClient::close_reason() const {
  return impl_->ws.reason();
}

boost::system::error_code WsClient::last_error() const {
  return impl_->read_ec;
}

HttpResult http_request(unsigned short port, http::verb method, const std::string& target,
                        const std::string& body,
                        const std::map<std::string, std::string>& headers) {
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
