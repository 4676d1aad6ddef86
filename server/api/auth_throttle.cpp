#include "server/api/auth_throttle.hpp"

#include <algorithm>

namespace krhr::server {

std::chrono::milliseconds AuthThrottle::wait(const std::string& key, Clock::time_point now) {
  const auto it = records_.find(key);
  if (it == records_.end()) return std::chrono::milliseconds(0);
  Record& r = it->second;
  if (now - r.last_failure >= policy_.forget_after) {
    records_.erase(it);
    return std::chrono::milliseconds(0);
  }
  if (now >= r.next_check) return std::chrono::milliseconds(0);
  ++r.refused;
  // Rounded up: a client told "wait 0 ms" would come back at once and be refused again.
  return std::chrono::ceil<std::chrono::milliseconds>(r.next_check - now);
}

AuthThrottle::Failure AuthThrottle::record_failure(const std::string& key, Clock::time_point now) {
  if (records_.size() >= policy_.max_addresses && !records_.contains(key)) forget_stale(now);
  Record& r = records_[key];
  if (r.failures > 0 && now - r.last_failure >= policy_.forget_after) r = Record{};
  ++r.failures;
  r.last_failure = now;
  std::chrono::milliseconds wait{0};
  if (r.failures >= policy_.free_failures) {
    wait = policy_.first_wait;
    for (int k = policy_.free_failures; k < r.failures && wait < policy_.max_wait; ++k)
      wait *= 2;
    wait = std::min(wait, policy_.max_wait);
  }
  r.next_check = now + wait;
  Failure f{r.failures, wait, r.refused};
  r.refused = 0;
  return f;
}

void AuthThrottle::record_success(const std::string& key) {
  records_.erase(key);
}

// Full: the expired records go; if none has expired, the one whose last failure is oldest.
void AuthThrottle::forget_stale(Clock::time_point now) {
  std::erase_if(records_, [&](const auto& kv) {
    return now - kv.second.last_failure >= policy_.forget_after;
  });
  if (records_.size() < policy_.max_addresses) return;
  const auto oldest = std::min_element(records_.begin(), records_.end(), [](auto& a, auto& b) {
    return a.second.last_failure < b.second.last_failure;
  });
  records_.erase(oldest);
}

}  // namespace krhr::server
