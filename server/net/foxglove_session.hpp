#pragma once

#include <array>
#include <atomic>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "server/api/router.hpp"
#include "server/net/abuse_window.hpp"
#include "server/net/foxglove_hub.hpp"
#include "server/net/pong_flow_control.hpp"
#include "server/net/stream.hpp"

namespace krhr::server {

namespace beast = boost::beast;
namespace websocket = boost::beast::websocket;

// One client of the Foxglove WebSocket protocol on /foxglove (subprotocol
// foxglove.websocket.v1, https://github.com/foxglove/ws-protocol): Foxglove, or any client of
// the protocol. It streams and never commands (a viewer): the server sends Server Info and
// Advertise, the client subscribes and unsubscribes, the server sends Message Data (binary:
// 0x01, uint32 subscription id, uint64 timestamp ns, the JSON message) for its subscriptions.
// Anything else the client sends is answered with a Status message.
//
// Everything runs on the connection's strand; the hub hands it batches with send_frame() and
// send_batch(), which post. At most one write is in flight. Telemetry ticks wait in a
// latest-only slot (a newer tick replaces an unwritten one: `frames_dropped`) and are
// flow-controlled by ping/pong like /ws (PongFlowControl, counting ticks); events wait in a
// bounded queue; a slow client never slows the loop or the other clients.
class FoxgloveSession : public std::enable_shared_from_this<FoxgloveSession> {
 public:
  static constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
  static constexpr std::size_t kMaxQueuedBatches = 256;  // events waiting; more are dropped
  static constexpr std::size_t kMaxQueuedTexts = 64;     // status replies waiting
  static constexpr std::size_t kMaxMessageBytes = 64 * 1024;

  // Whether a Sec-WebSocket-Protocol header offers kSubprotocol.
  [[nodiscard]] static bool offers_subprotocol(std::string_view header) noexcept;

  FoxgloveSession(WsStream&& stream, FoxgloveHub& hub, std::string remote);

  // Completes the upgrade `req` (selecting kSubprotocol), then sends Server Info and Advertise.
  void run(HttpRequest req);

  // Any thread.
  void send_frame(std::shared_ptr<const FoxgloveBatch> frame);
  void send_batch(std::shared_ptr<const FoxgloveBatch> batch);
  void close(websocket::close_code code, std::string reason);

  [[nodiscard]] bool subscribed() const noexcept { return subscription_count_.load() > 0; }
  [[nodiscard]] std::uint64_t messages_sent() const noexcept { return messages_sent_.load(); }
  [[nodiscard]] std::uint64_t frames_dropped() const noexcept { return frames_dropped_.load(); }
  [[nodiscard]] const std::string& remote() const noexcept { return remote_; }

 private:
  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void handle_text(std::string_view text);
  void subscribe(const nlohmann::json& message);
  void unsubscribe(const nlohmann::json& message);
  void status(int level, std::string message);
  void malformed(std::string message);
  void enqueue_text(std::string text);
  void do_write();
  // Whether a batch holds a message for one of our subscriptions.
  [[nodiscard]] bool wants(const FoxgloveBatch& batch) const;
  // The next message of the batch being written for one of our subscriptions, or none.
  [[nodiscard]] const FoxgloveMessage* next_message(std::uint32_t& subscription);
  void on_write(beast::error_code ec);
  void fail(beast::error_code ec);

  WsStream ws_;  // plain or TLS
  FoxgloveHub& hub_;
  const std::string remote_;
  beast::flat_buffer read_buffer_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id -> channel id
  std::map<std::uint32_t, std::uint32_t> by_channel_;     // channel id -> subscription id
  std::deque<std::shared_ptr<const std::string>> texts_;
  std::deque<std::shared_ptr<const FoxgloveBatch>> batches_;
  std::shared_ptr<const FoxgloveBatch> frame_slot_;
  std::shared_ptr<const FoxgloveBatch> writing_batch_;  // being written, message by message
  std::size_t writing_index_ = 0;
  std::shared_ptr<const std::string> writing_text_;
  std::array<char, 13> header_{};  // Message Data header of the message being written
  bool open_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool closed_ = false;
  AbuseWindow abuse_;
  PongFlowControl flow_;
  std::atomic<int> subscription_count_{0};
  std::atomic<std::uint64_t> messages_sent_{0};
  std::atomic<std::uint64_t> frames_dropped_{0};
};

}  // namespace krhr::server
