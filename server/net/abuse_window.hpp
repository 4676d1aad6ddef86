#pragma once

#include <chrono>
#include <cstddef>
#include <deque>

namespace krhr::server {

// Counts a client's malformed messages over a sliding window; says when there were too many
// (the session then closes the connection with a policy error).
class AbuseWindow {
 public:
  static constexpr std::size_t kLimit = 50;  // malformed messages per window: then close
  static constexpr std::chrono::seconds kWindow{10};

  // One more malformed message; true when the limit is exceeded.
  bool note(std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now()) {
    times_.push_back(now);
    while (!times_.empty() && now - times_.front() > kWindow)
      times_.pop_front();
    return times_.size() > kLimit;
  }

 private:
  std::deque<std::chrono::steady_clock::time_point> times_;
};

}  // namespace krhr::server
