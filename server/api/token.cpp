#include "server/api/token.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>

#include "server/api/peer_key.hpp"
#include "server/api/rest_api.hpp"

namespace krhr::server {
namespace {

constexpr std::string_view kHexDigits = "0123456789abcdefABCDEF";
constexpr std::string_view kTokenAlphabet =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-._~";
constexpr std::string_view kHowToMakeOne =
    "make one with `krhr token` or `openssl rand -hex 16` (32 hex digits = 128 bits)";

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

std::string_view header(const HttpRequest& req, http::field f) {
  const auto it = req.find(f);
  return it == req.end() ? std::string_view()
                         : std::string_view(it->value().data(), it->value().size());
}

// Calls `f` with every entry of the comma-separated Sec-WebSocket-Protocol list; stops when it
// answers true.
template <typename F>
bool any_ws_protocol(const HttpRequest& req, F&& f) {
  std::string_view list = header(req, http::field::sec_websocket_protocol);
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    if (f(trim(list.substr(0, comma)))) return true;
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return false;
}

std::string seconds_text(std::chrono::milliseconds ms) {
  const double s = static_cast<double>(ms.count()) / 1000.0;
  char text[32];
  std::snprintf(text, sizeof text, s == std::floor(s) ? "%.0f s" : "%.1f s", s);
  return text;
}

}  // namespace

std::string random_token() {
  std::array<unsigned char, 16> bytes{};
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  if (!urandom.read(reinterpret_cast<char*>(bytes.data()), bytes.size())) {
    std::random_device device;
    for (std::size_t i = 0; i < bytes.size(); i += 4) {
      const std::uint32_t word = device();
      for (std::size_t k = 0; k < 4; ++k)
        bytes[i + k] = static_cast<unsigned char>(word >> (8 * k));
    }
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes.size());
  for (const unsigned char b : bytes) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0x0F]);
  }
  return out;
}

bool tokens_equal(std::string_view expected, std::string_view given) noexcept {
  if (expected.empty()) return false;
  unsigned diff = expected.size() == given.size() ? 0U : 1U;
  for (std::size_t i = 0; i < given.size(); ++i) {
    const unsigned char e = static_cast<unsigned char>(expected[i % expected.size()]);
    diff |= static_cast<unsigned>(e ^ static_cast<unsigned char>(given[i]));
  }
  return diff == 0;
}

std::optional<std::string> token_problem(std::string_view token) {
  if (token.empty()) return "the operator token is empty; " + std::string(kHowToMakeOne);
  const std::string folded = lower(token);
  if (token == kUnitPlaceholderToken || folded.find("change-me") != std::string::npos ||
      folded.find("changeme") != std::string::npos) {
    return "the operator token is the placeholder of the systemd unit; replace it (sudo "
           "systemctl edit krhr): " +
           std::string(kHowToMakeOne);
  }
  if (const std::size_t bad = token.find_first_not_of(kTokenAlphabet); bad != token.npos) {
    return "the operator token may only contain A-Z a-z 0-9 - . _ ~ (it travels in URLs and "
           "headers as it is), not '" +
           std::string(1, token[bad]) + "' at position " + std::to_string(bad + 1) + "; " +
           std::string(kHowToMakeOne);
  }
  const bool hex = token.find_first_not_of(kHexDigits) == std::string_view::npos;
  const std::size_t bits = token.size() * (hex ? 4 : 6);
  if (bits < kMinTokenBits) {
    return "the operator token must carry at least " + std::to_string(kMinTokenBits) +
           " bits: this one has " + std::to_string(token.size()) + " characters (" +
           std::to_string(bits) + " bits at " + (hex ? "4 bits per hex digit" : "6 bits each") +
           "); " + std::string(kHowToMakeOne);
  }
  std::array<bool, 256> seen{};
  int distinct = 0;
  for (const char c : token) {
    auto& s = seen[static_cast<unsigned char>(c)];
    if (!s) ++distinct;
    s = true;
  }
  if (distinct < 8) {
    return "the operator token repeats too few characters (" + std::to_string(distinct) +
           " different) to be random; " + std::string(kHowToMakeOne);
  }
  return std::nullopt;
}

std::optional<std::string_view> bearer_token(const HttpRequest& req) noexcept {
  const std::string_view value = header(req, http::field::authorization);
  constexpr std::string_view kScheme = "Bearer ";
  if (value.size() <= kScheme.size() || value.substr(0, kScheme.size()) != kScheme) {
    return std::nullopt;
  }
  return value.substr(kScheme.size());
}

BearerCheck check_bearer(const HttpRequest& req, std::string_view operator_token) noexcept {
  const auto presented = bearer_token(req);
  if (!presented) return BearerCheck::kMissing;
  return tokens_equal(operator_token, *presented) ? BearerCheck::kOk : BearerCheck::kWrong;
}

std::optional<BearerRefusal> bearer_refusal(BearerCheck check, std::string_view action) {
  switch (check) {
    case BearerCheck::kMissing:
      return BearerRefusal{http::status::unauthorized, "unauthorized",
                           std::string(action) + " needs Authorization: Bearer <operator token>"};
    case BearerCheck::kWrong:
      return BearerRefusal{http::status::forbidden, "forbidden",
                           "the bearer token is not the operator token"};
    case BearerCheck::kOk:
      break;
  }
  return std::nullopt;
}

HttpResponse bearer_refusal_response(const HttpRequest& req, const BearerRefusal& refusal) {
  HttpResponse res = json_error(req, refusal.status, refusal.code, "", refusal.message);
  if (refusal.status == http::status::unauthorized) {
    res.set(http::field::www_authenticate, "Bearer");
  }
  return res;
}

std::string presented_upgrade_token(const HttpRequest& upgrade) {
  std::string token;
  any_ws_protocol(upgrade, [&](std::string_view p) {
    if (!p.starts_with(kWsTokenProtocolPrefix)) return false;
    token = p.substr(kWsTokenProtocolPrefix.size());
    return true;
  });
  if (!token.empty()) return token;
  if (const auto bearer = bearer_token(upgrade)) return std::string(*bearer);
  return query_value(std::string_view(upgrade.target().data(), upgrade.target().size()), "token");
}

bool offers_ws_protocol(const HttpRequest& upgrade) {
  return any_ws_protocol(upgrade, [](std::string_view p) { return p == kWsProtocol; });
}

OperatorAuth::OperatorAuth(std::string token, ThrottlePolicy policy,
                           std::function<void(std::string_view)> report)
    : token_(std::move(token)), report_(std::move(report)), throttle_(policy) {
  if (auto problem = token_problem(token_)) throw std::invalid_argument(*problem);
}

AuthResult OperatorAuth::verify(std::string_view presented, const boost::asio::ip::address& peer,
                                std::string_view via) {
  if (presented.empty()) return {AuthVerdict::kWrong, {}};  // nothing presented, nothing to slow
  const std::string key = peer_key(peer);
  const Clock::time_point now = Clock::now();
  std::string report;
  AuthResult result;
  {
    std::lock_guard lock(mutex_);
    if (const auto wait = throttle_.wait(key, now); wait.count() > 0) {
      ++counters_.throttled;
      return {AuthVerdict::kThrottled, wait};
    }
    if (tokens_equal(token_, presented)) {
      throttle_.record_success(key);
      return {AuthVerdict::kOperator, {}};
    }
    ++counters_.failures;
    const AuthThrottle::Failure f = throttle_.record_failure(key, now);
    result = {AuthVerdict::kWrong, f.wait};
    report = report_text(key, via, f, now);
  }
  if (!report.empty() && report_) report_(report);
  return result;
}

std::string OperatorAuth::report_text(const std::string& key, std::string_view via,
                                      const AuthThrottle::Failure& f, Clock::time_point now) {
  if (now - report_window_start_ >= std::chrono::minutes(1)) {
    report_window_start_ = now;
    reports_in_window_ = 0;
  }
  if (reports_in_window_ >= kReportsPerMinute) {
    ++unreported_;
    return {};
  }
  ++reports_in_window_;
  std::string text = "wrong operator token from " + key + " (" + std::string(via) + "), failure " +
                     std::to_string(f.failures) + " from this address";
  if (f.refused_meanwhile > 0) {
    text += ", " + std::to_string(f.refused_meanwhile) + " more unchecked while it had to wait";
  }
  if (f.wait.count() > 0) {
    text += "; its tokens are not checked for the next " + seconds_text(f.wait);
  }
  if (unreported_ > 0) {
    text += " (and " + std::to_string(unreported_) + " wrong tokens not reported one by one)";
    unreported_ = 0;
  }
  return text;
}

AuthCounters OperatorAuth::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace krhr::server
