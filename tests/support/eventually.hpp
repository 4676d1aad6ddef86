#pragma once

#include <chrono>
#include <thread>

namespace krhr::test {

// Polls `condition` until it holds; false only after `timeout` (generous by default: this
// machine stalls for hundreds of milliseconds, and a test must wait for conditions, never for
// a time).
template <typename Condition>
bool eventually(Condition condition, std::chrono::milliseconds timeout = std::chrono::seconds(60),
                std::chrono::milliseconds interval = std::chrono::milliseconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(interval);
  }
  return condition();
}

}  // namespace krhr::test
