#pragma once

#include <array>
#include <boost/beast/websocket.hpp>
#include <charconv>
#include <cstdint>
#include <string_view>

namespace krhr::server {

// Flow control of a latest-only stream (telemetry states on /ws, telemetry ticks on /foxglove)
// by WebSocket ping/pong.
//
// A latest-only slot alone is not enough: the kernel's socket buffers (ours, and the client's
// receive buffer, which Linux autotunes to megabytes) are a queue too, and would hold seconds of
// stale items for a client that stopped reading. So every few items the session writes a ping
// whose payload is the number of items written before it; a client answers a ping only once it
// has read everything before it, so the pong's number is how many items the client has consumed.
// An item is written only while fewer than kWindow items are unconfirmed; beyond that the
// session's slot keeps the latest (the rest are dropped) until a pong confirms progress. A
// client that stops reading therefore holds at most kWindow stale items in the pipe, and as soon
// as it reads them and answers the ping behind them it gets the current one. Every standard
// client answers pings, so nothing is asked of the client; the window covers many round trips
// of a healthy client at 500 Hz, so it never throttles one.
//
// Not thread-safe: the session's strand owns it.
class PongFlowControl {
 public:
  static constexpr std::uint64_t kWindow = 16;    // items written but not yet confirmed, at most
  static constexpr std::uint64_t kPingEvery = 4;  // a ping after this many items (and when full)

  // Whether another item may be written now.
  [[nodiscard]] bool may_write() const noexcept { return written_ - confirmed_ < kWindow; }
  void wrote() noexcept { ++written_; }

  // Whether a ping should be written before the next item.
  [[nodiscard]] bool ping_due() const noexcept {
    if (written_ == pinged_) return false;  // the latest ping covers every item
    return written_ - pinged_ >= kPingEvery || written_ - confirmed_ >= kWindow;
  }
  // The payload of the ping to write now: the number of items written so far.
  [[nodiscard]] const boost::beast::websocket::ping_data& next_ping() {
    pinged_ = written_;
    std::array<char, 24> digits{};
    const auto r = std::to_chars(digits.data(), digits.data() + digits.size(), pinged_);
    // (const char*: with a char* the overload taking a string-like and a position would win)
    const char* first = digits.data();
    payload_.assign(first, static_cast<std::size_t>(r.ptr - first));
    return payload_;
  }
  // A pong arrived; true when it confirmed more items (a waiting item may be written now).
  // Anything else (an empty keep-alive pong, an unsolicited one, a number never sent) confirms
  // nothing.
  bool on_pong(std::string_view payload) noexcept {
    std::uint64_t n = 0;
    const char* end = payload.data() + payload.size();
    const auto [ptr, ec] = std::from_chars(payload.data(), end, n);
    if (payload.empty() || ec != std::errc() || ptr != end) return false;
    if (n <= confirmed_ || n > pinged_) return false;
    confirmed_ = n;
    return true;
  }

  [[nodiscard]] std::uint64_t written() const noexcept { return written_; }

 private:
  std::uint64_t written_ = 0;    // items handed to the socket
  std::uint64_t confirmed_ = 0;  // of those, read by the client (the latest pong)
  std::uint64_t pinged_ = 0;     // the count carried by the latest ping
  boost::beast::websocket::ping_data payload_;
};

}  // namespace krhr::server
