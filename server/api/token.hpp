#pragma once

#include <boost/asio/ip/address.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "server/api/auth_throttle.hpp"
#include "server/api/router.hpp"

namespace krhr::server {

// A fresh operator token: 128 random bits from the kernel (/dev/urandom, else
// std::random_device), as 32 lowercase hex digits.
[[nodiscard]] std::string random_token();

// Equality whose duration does not depend on where the strings differ (it does depend on the
// length of `given`, which an attacker knows anyway).
[[nodiscard]] bool tokens_equal(std::string_view expected, std::string_view given) noexcept;

// The value of Environment=KRHR_TOKEN= in the shipped systemd unit, which must be replaced.
inline constexpr std::string_view kUnitPlaceholderToken = "change-me-to-a-long-random-secret";
inline constexpr std::size_t kMinTokenBits = 128;

// Why `token` may not be the operator token, or nothing when it may: it must carry at least
// 128 bits by the count of its alphabet (4 bits per character when it is all hex digits, else
// 6 for the characters A-Z a-z 0-9 - . _ ~, the only ones allowed, since the token travels in
// URLs and headers as it is), have at least 8 different characters, and not be the unit's
// placeholder. The text says how to make a good one.
[[nodiscard]] std::optional<std::string> token_problem(std::string_view token);

// The token after `Authorization: Bearer `, if the request carries one.
[[nodiscard]] std::optional<std::string_view> bearer_token(const HttpRequest& req) noexcept;

// The one check of REST writes: `Authorization: Bearer <token>` against the operator token.
enum class BearerCheck : std::uint8_t { kMissing, kWrong, kOk };
[[nodiscard]] BearerCheck check_bearer(const HttpRequest& req,
                                       std::string_view operator_token) noexcept;

// What every REST write answers when the bearer check fails: 401 `unauthorized` without a
// token (with `WWW-Authenticate: Bearer`), 403 `forbidden` with a wrong one; `action` names what
// was asked ("saving a parameter set"). Nothing for kOk.
struct BearerRefusal {
  http::status status;
  std::string code;
  std::string message;
};
[[nodiscard]] std::optional<BearerRefusal> bearer_refusal(BearerCheck check,
                                                          std::string_view action);
// The refusal as a JSON error response (the WWW-Authenticate header on a 401).
[[nodiscard]] HttpResponse bearer_refusal_response(const HttpRequest& req,
                                                   const BearerRefusal& refusal);

// The WebSocket subprotocol that carries the token in a browser's upgrade request (the one
// header a page can set): the page offers `krhr` and `krhr.token.<TOKEN>`; the server answers
// `krhr`.
inline constexpr std::string_view kWsProtocol = "krhr";
inline constexpr std::string_view kWsTokenProtocolPrefix = "krhr.token.";

// The token a WebSocket upgrade presents: the `krhr.token.` subprotocol, else `Authorization:
// Bearer`, else `?token=` of the target (scripts of earlier versions); "" when none.
[[nodiscard]] std::string presented_upgrade_token(const HttpRequest& upgrade);
// Whether the upgrade offers the `krhr` subprotocol (then the answer must name it).
[[nodiscard]] bool offers_ws_protocol(const HttpRequest& upgrade);

// What the server does with a token a client presents.
enum class AuthVerdict : std::uint8_t {
  kOperator,   // the operator token
  kWrong,      // compared and wrong: recorded
  kThrottled,  // not compared: this address made too many wrong guesses lately
};
struct AuthResult {
  AuthVerdict verdict = AuthVerdict::kWrong;
  std::chrono::milliseconds retry_after{0};  // kThrottled: when a token will be checked again
};
struct AuthCounters {
  std::uint64_t failures = 0;   // wrong tokens
  std::uint64_t throttled = 0;  // tokens not checked because their address had to wait
};

// The operator token and the guard against guessing it: every token a client presents goes
// through verify(), which slows wrong guesses per address (AuthThrottle) and reports each
// wrong token, with the address and the way it came, to `report` (the session's events and the
// log; never the token itself). At most kReportsPerMinute reports a minute: a flood from many
// addresses is summed up in the next report instead of filling the log. Thread-safe.
class OperatorAuth {
 public:
  using Clock = AuthThrottle::Clock;
  static constexpr int kReportsPerMinute = 60;

  // Throws std::invalid_argument with token_problem() when the token is not acceptable.
  OperatorAuth(std::string token, ThrottlePolicy policy,
               std::function<void(std::string_view line)> report);

  // `via` names the channel for the report ("WebSocket /ws", "REST PUT /api/params/x"). An
  // empty `presented` (no token) is kWrong without being counted.
  [[nodiscard]] AuthResult verify(std::string_view presented, const boost::asio::ip::address& peer,
                                  std::string_view via);
  // Constant-time comparison with the operator token, without throttling or reporting (for a
  // request whose token verify() has already judged).
  [[nodiscard]] bool matches(std::string_view presented) const noexcept {
    return tokens_equal(token_, presented);
  }
  [[nodiscard]] const std::string& token() const noexcept { return token_; }
  [[nodiscard]] AuthCounters counters() const;
  [[nodiscard]] const ThrottlePolicy& policy() const noexcept { return throttle_.policy(); }

 private:
  std::string report_text(const std::string& key, std::string_view via,
                          const AuthThrottle::Failure& f, Clock::time_point now);

  const std::string token_;
  std::function<void(std::string_view)> report_;
  mutable std::mutex mutex_;  // everything below
  AuthThrottle throttle_;
  AuthCounters counters_;
  Clock::time_point report_window_start_{};
  int reports_in_window_ = 0;
  std::uint64_t unreported_ = 0;
};

}  // namespace krhr::server
