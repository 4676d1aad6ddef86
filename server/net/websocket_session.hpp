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
// Flow control of telemetry by WebSocket ping/pong. The latest-only slot alone is not enough:
// the kernel's socket buffers (ours, and the client's receive buffer, which Linux autotunes to
// megabytes) are a queue too, and would hold seconds of stale states for a client that stopped
// reading. So every few states the session writes a ping whose payload is the number of states
// written before it; a client answers a ping only once it has read everything before it, so the
// pong's number is how many states the client has consumed. A state is written only while fewer
// than kStateWindow states are unconfirmed; beyond that the slot keeps the latest (the rest are
// dropped) until a pong confirms progress. A client that stops reading therefore holds at most
// kStateWindow stale states in the pipe, and as soon as it reads them and answers the ping behind
// them it gets the current state. Every standard client answers pings, so nothing is asked of
// the client; the window covers many round trips of a healthy client at 500 Hz, so it never
// throttles one. (A browser answers in its network stack even while the page's script is busy,
// until its own buffer is full: Chromium queues about 180 kB, ~56 states, on top of the window.)
class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::size_t kMaxQueuedMessages = 256;
  static constexpr std::size_t kAbuseLimit = 50;  // malformed messages per window: then close
  static constexpr std::chrono::seconds kAbuseWindow{10};
  // Telemetry flow control: states written but not yet confirmed by a pong, at most; a ping
  // follows every kPingEveryStates states (and whenever the window is full).
  static constexpr std::uint64_t kStateWindow = 16;
  static constexpr std::uint64_t kPingEveryStates = 4;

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
  [[nodiscard]] bool ping_due() const noexcept;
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
  std::deque<std::chrono::steady_clock::time_point> abuse_;
  std::uint64_t states_written_ = 0;    // states handed to the socket
  std::uint64_t states_confirmed_ = 0;  // of those, read by the client (the latest pong)
  std::uint64_t states_pinged_ = 0;     // the count carried by the latest ping
  websocket::ping_data ping_payload_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> states_sent_{0};
  std::atomic<std::uint64_t> queue_dropped_{0};
};

}  // namespace krhr::server
