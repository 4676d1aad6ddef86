#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>

namespace krhr::server {

// How fast one client address may guess the operator token.
struct ThrottlePolicy {
  int free_failures = 5;                       // wrong tokens checked without any wait
  std::chrono::milliseconds first_wait{1000};  // after the last free failure
  std::chrono::milliseconds max_wait{60000};   // the wait doubles with each failure up to this
  std::chrono::seconds forget_after{900};      // an address's failures expire after this quiet time
  std::size_t max_addresses = 4096;            // addresses remembered (the stalest are forgotten)
};

// Wrong-token attempts per client address (peer_key()). After `free_failures` wrong tokens,
// an address must wait before its next token is checked at all: `first_wait`, doubling with
// every further failure up to `max_wait`. Tokens presented while waiting are not compared (so
// guessing learns nothing), only counted. A right token clears the address's record. Not
// thread-safe (OperatorAuth guards it); the time is passed in, so tests need no sleeping.
class AuthThrottle {
 public:
  using Clock = std::chrono::steady_clock;

  explicit AuthThrottle(ThrottlePolicy policy = {}) : policy_(policy) {}

  // Zero when a token from `key` may be checked at `now`; else how long it must still wait.
  // A positive answer counts the attempt as refused.
  [[nodiscard]] std::chrono::milliseconds wait(const std::string& key, Clock::time_point now);

  struct Failure {
    int failures = 0;                     // consecutive wrong tokens of this address
    std::chrono::milliseconds wait{0};    // before its next token is checked
    std::uint64_t refused_meanwhile = 0;  // attempts refused since the previous failure
  };
  Failure record_failure(const std::string& key, Clock::time_point now);
  void record_success(const std::string& key);

  [[nodiscard]] std::size_t addresses() const noexcept { return records_.size(); }
  [[nodiscard]] const ThrottlePolicy& policy() const noexcept { return policy_; }

 private:
  struct Record {
    int failures = 0;
    Clock::time_point last_failure;
    Clock::time_point next_check;
    std::uint64_t refused = 0;
  };
  void forget_stale(Clock::time_point now);

  ThrottlePolicy policy_;
  std::unordered_map<std::string, Record> records_;
};

}  // namespace krhr::server
