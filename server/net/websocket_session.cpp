#include "server/net/websocket_session.hpp"

#include <array>

#include "server/api/command_parser.hpp"
#include "server/api/messages.hpp"
#include "server/api/token.hpp"

namespace krhr::server {
namespace {

namespace net = boost::asio;

// Messages beyond kMaxMessageBytes are answered with an error and skipped; beyond this hard
// limit the connection is closed by the WebSocket layer (1009).
constexpr std::size_t kHardMessageLimit = 8 * 1024 * 1024;
constexpr std::size_t kReadChunk = 16 * 1024;

}  // namespace

WebSocketSession::WebSocketSession(WsStream&& stream, SessionHost& host, ClientId id,
                                   bool has_token, std::string remote)
    : ws_(std::move(stream)),
      host_(host),
      id_(id),
      has_token_(has_token),
      remote_(std::move(remote)) {}

void WebSocketSession::run(HttpRequest req) {
  // The WebSocket layer has its own timeouts (handshake, idle with keep-alive pings).
  ws_.tcp().expires_never();
  const bool krhr_protocol = offers_ws_protocol(req);
  auto self = shared_from_this();
  auto request = std::make_shared<HttpRequest>(std::move(req));
  ws_.visit([&](auto& ws) {
    ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws.set_option(websocket::stream_base::decorator([krhr_protocol](websocket::response_type& res) {
      res.set(beast::http::field::server, "krhr/" KRHR_VERSION);
      // A browser that offered subprotocols (the page: `krhr` and the token's) fails the
      // connection unless the answer names one of them; never the token's.
      if (krhr_protocol)
        res.set(beast::http::field::sec_websocket_protocol, std::string(kWsProtocol));
    }));
    ws.read_message_max(kHardMessageLimit);
    ws.auto_fragment(false);
    // Pongs arrive while a read is pending (one always is). The stream is a member: `this`
    // lives as long as any of its operations.
    ws.control_callback([this](websocket::frame_type kind, beast::string_view payload) {
      on_control(kind, payload);
    });
    ws.async_accept(*request, [self, request](beast::error_code ec) { self->on_accept(ec); });
  });
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) return fail(ec);
  open_ = true;
  queue_.push_back(std::make_shared<const std::string>(host_.on_ws_open(shared_from_this())));
  do_write();
  do_read();
}

void WebSocketSession::do_read() {
  ws_.visit([&](auto& ws) {
    ws.async_read_some(
        read_buffer_, kReadChunk,
        [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_read(ec, n); });
  });
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t bytes) {
  if (ec) return fail(ec);
  if (discarding_ || read_buffer_.size() > kMaxMessageBytes) {
    if (!discarding_) discarded_bytes_ = read_buffer_.size() - bytes;
    discarding_ = true;
    discarded_bytes_ += bytes;
    read_buffer_.clear();
  }
  if (ws_.visit([](auto& ws) { return ws.is_message_done(); })) finish_message();
  if (!closing_) do_read();
}

void WebSocketSession::finish_message() {
  if (discarding_) {
    const std::size_t size = discarded_bytes_;
    discarding_ = false;
    discarded_bytes_ = 0;
    note_abuse();
    reply_error("too_large", "message of " + std::to_string(size) + " bytes; at most " +
                                 std::to_string(kMaxMessageBytes) + " bytes are accepted");
    return;
  }
  if (ws_.visit([](auto& ws) { return ws.got_binary(); })) {
    read_buffer_.clear();
    note_abuse();
    reply_error("binary", "binary messages are not accepted; send JSON text");
    return;
  }
  const auto data = read_buffer_.cdata();
  const std::string_view text(static_cast<const char*>(data.data()), data.size());
  host_.on_ws_message(shared_from_this(), text);
  read_buffer_.clear();
}

void WebSocketSession::reply_error(std::string code, std::string message) {
  ErrorReply e;
  e.code = std::move(code);
  e.message = std::move(message);
  enqueue(std::make_shared<const std::string>(encode_error(e)));
}

void WebSocketSession::note_abuse() {
  if (abuse_.note() && !closing_) {
    closing_ = true;
    ws_.visit([&](auto& ws) {
      ws.async_close(websocket::close_reason(websocket::close_code::policy_error,
                                             "too many malformed messages"),
                     [self = shared_from_this()](beast::error_code ec) { self->fail(ec); });
    });
  }
}

void WebSocketSession::send(std::shared_ptr<const std::string> message) {
  net::post(ws_.get_executor(), [self = shared_from_this(), m = std::move(message)]() mutable {
    self->enqueue(std::move(m));
  });
}

void WebSocketSession::send_state(std::shared_ptr<const std::string> state) {
  net::post(ws_.get_executor(), [self = shared_from_this(), s = std::move(state)]() mutable {
    if (!self->open_ || self->closed_) return;
    if (self->state_slot_) self->dropped_.fetch_add(1);
    self->state_slot_ = std::move(s);
    self->do_write();
  });
}

void WebSocketSession::close(websocket::close_code code, std::string reason) {
  net::post(ws_.get_executor(), [self = shared_from_this(), code, r = std::move(reason)] {
    if (!self->open_ || self->closing_ || self->closed_) return;
    self->closing_ = true;
    self->ws_.visit([&](auto& ws) {
      ws.async_close(websocket::close_reason(code, r),
                     [self](beast::error_code ec) { self->fail(ec); });
    });
  });
}

void WebSocketSession::enqueue(std::shared_ptr<const std::string> message) {
  if (closed_) return;
  if (queue_.size() >= kMaxQueuedMessages) {
    queue_dropped_.fetch_add(1);
    return;
  }
  queue_.push_back(std::move(message));
  do_write();
}

void WebSocketSession::on_control(websocket::frame_type kind, beast::string_view payload) {
  if (kind != websocket::frame_type::pong) return;
  // Inside the read operation: start the write (a waiting state) from a fresh handler.
  if (flow_.on_pong(std::string_view(payload.data(), payload.size())) && state_slot_) {
    net::post(ws_.get_executor(), [self = shared_from_this()] { self->do_write(); });
  }
}

void WebSocketSession::do_write() {
  if (!open_ || writing_ || closing_ || closed_) return;
  auto self = shared_from_this();
  auto done = [self](beast::error_code ec, std::size_t n) { self->on_write(ec, n); };
  ws_.visit([](auto& ws) { ws.text(true); });
  if (!queue_.empty()) {
    writing_message_ = std::move(queue_.front());
    queue_.pop_front();
    writing_ = true;
    ws_.visit([&](auto& ws) { ws.async_write(net::buffer(*writing_message_), std::move(done)); });
  } else if (flow_.ping_due()) {
    // Behind every state written so far: its pong proves the client has read them all.
    writing_ = true;
    ws_.visit([&](auto& ws) {
      ws.async_ping(flow_.next_ping(), [self](beast::error_code ec) { self->on_write(ec, 0); });
    });
  } else if (state_slot_ && flow_.may_write()) {
    writing_state_ = std::move(state_slot_);
    state_slot_.reset();
    writing_suffix_ = state_suffix(dropped_.load());
    writing_ = true;
    const std::array<net::const_buffer, 2> buffers{net::buffer(*writing_state_),
                                                   net::buffer(writing_suffix_)};
    flow_.wrote();
    states_sent_.fetch_add(1);
    ws_.visit([&](auto& ws) { ws.async_write(buffers, std::move(done)); });
  }
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t) {
  writing_ = false;
  writing_message_.reset();
  writing_state_.reset();
  if (ec) return fail(ec);
  do_write();
}

void WebSocketSession::fail(beast::error_code) {
  if (closed_) return;
  closed_ = true;
  queue_.clear();
  state_slot_.reset();
  if (open_) host_.on_ws_close(*this);
  beast::error_code ignored;
  ws_.tcp().socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
}

}  // namespace krhr::server
