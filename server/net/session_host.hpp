#pragma once

#include <filesystem>
#include <memory>
#include <string_view>

#include "server/api/router.hpp"
#include "server/api/token.hpp"
#include "server/net/origin_policy.hpp"

namespace krhr::server {

class FoxgloveHub;
class WebSocketSession;

// What the HTTP and WebSocket sessions need from the server that owns them. Called from io
// threads: implementations guard their own state.
class SessionHost {
 public:
  virtual ~SessionHost() = default;

  [[nodiscard]] virtual const Router& router() const = 0;
  [[nodiscard]] virtual const std::filesystem::path& web_root() const = 0;  // canonical, or empty
  [[nodiscard]] virtual const OriginPolicy& origin_policy() const = 0;
  // The operator token and its guard: every token a client presents goes through verify().
  [[nodiscard]] virtual OperatorAuth& auth() = 0;
  // The station serves TLS: a plain connection is only redirected to https.
  [[nodiscard]] virtual bool tls() const = 0;
  virtual void count_http_request() noexcept = 0;
  // SO_SNDBUF of every connection as accepted (0: the kernel's, autotuned), to which a
  // connection returns after a streamed response widened it.
  [[nodiscard]] virtual int send_buffer_bytes() const = 0;

  // The WebSocket handshake completed. Registers the client and returns its hello message,
  // which the session sends before anything else.
  [[nodiscard]] virtual std::string on_ws_open(const std::shared_ptr<WebSocketSession>& s) = 0;
  // One complete text message (at most kMaxMessageBytes), on the session's strand.
  virtual void on_ws_message(const std::shared_ptr<WebSocketSession>& s, std::string_view text) = 0;
  // The connection ended (called once, on the session's strand).
  virtual void on_ws_close(WebSocketSession& s) = 0;

  // The live Foxglove stream, for /foxglove upgrades.
  [[nodiscard]] virtual FoxgloveHub& foxglove_hub() = 0;
};

}  // namespace krhr::server
