#pragma once

#include <atomic>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "server/api/operator_lease.hpp"
#include "server/api/router.hpp"
#include "server/net/abuse_window.hpp"
#include "server/net/pong_flow_control.hpp"
#include "server/net/session_host.hpp"
#include "server/net/stream.hpp"

namespace krhr::server {

namespace beast = boost::beast;
namespace websocket = boost::beast::websocket;

// One browser on /ws, over plain TCP or TLS (WsStream). Everything runs on the connection's
// strand; other threads hand it messages with send() and send_state(), which post.
//
// Writes: at most one in flight. Control messages (hello, acks, errors, events) wait in a
// bounded queue; telemetry waits in a latest-only slot: a newer state replaces an unwritten
// one and counts as `dropped` for this client.
//
// Telemetry is flow-controlled by WebSocket ping/pong (PongFlowControl): a client that stops
// reading holds at most kStateWindow stale states in the pipe and gets the current state as
// soon as it reads again. (A browser answers pings in its network stack even while the page's
// script is busy, until its own buffer is full: Chromium queues about 180 kB, ~56 states, on top
// of the window.)
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::size_t kMaxQueuedMessages = 256;
  // Telemetry flow control: states written but not yet confirmed by a pong, at most.
  static constexpr std::uint64_t kStateWindow = PongFlowControl::kWindow;

  WebSocketSession(WsStream&& stream, SessionHost& host, ClientId id, bool has_token,
                   std::string remote);

  // Completes the upgrade `req` (answering the `krhr` subprotocol when it is offered), then
  // sends hello and starts reading.
  void run(HttpRequest req);

  // Any thread.
  void send(std::shared_ptr<const std::string> message);
  void send_state(std::shared_ptr<const std::string> state_without_closing_brace);
  void close(websocket::close_code code, std::string reason);

  // On the session's strand (from SessionHost::on_ws_message): one more malformed message.
  void note_abuse();

  [[nodiscard]] ClientId id() const noexcept { return id_; }
  [[nodiscard]] bool has_token() const noexcept { return has_token_; }
  [[nodiscard]] const std::string& remote() const noexcept { return remote_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(); }
  [[nodiscard]] std::uint64_t states_sent() const noexcept { return states_sent_.load(); }
  [[nodiscard]] std::uint64_t messages_dropped() const noexcept { return queue_dropped_.load(); }

 private:
  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void finish_message();
  void reply_error(std::string code, std::string message);
  void enqueue(std::shared_ptr<const std::string> message);
  void on_control(websocket::frame_type kind, beast::string_view payload);
  void do_write();
  void on_write(beast::error_code ec, std::size_t bytes);
  void fail(beast::error_code ec);

  WsStream ws_;
  SessionHost& host_;
  const ClientId id_;
  const bool has_token_;
  const std::string remote_;
  beast::flat_buffer read_buffer_;
  bool discarding_ = false;  // the current message exceeded the limit: skip to its end
  std::size_t discarded_bytes_ = 0;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::shared_ptr<const std::string> state_slot_;
  std::shared_ptr<const std::string> writing_message_;
  std::shared_ptr<const std::string> writing_state_;
  std::string writing_suffix_;
  bool open_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
  AbuseWindow abuse_;
  PongFlowControl flow_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> states_sent_{0};
  std::atomic<std::uint64_t> queue_dropped_{0};
};

}  // namespace krhr::server
