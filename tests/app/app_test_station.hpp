#pragma once

// A `krhr --sim` child for the app tests: a fresh port, a token, no pose printing, the source
// configuration; its REST API at hand.
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "tests/app/krhr_child.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::app::test {

inline constexpr const char* kAppToken = "app-test-token-0123456789abcdef";

inline std::vector<std::string> sim_args(const std::filesystem::path& db,
                                         std::vector<std::string> more = {}) {
  std::vector<std::string> args = {"--sim",
                                   "--port",
                                   "0",
                                   "--db",
                                   db.string(),
                                   "--token",
                                   kAppToken,
                                   "--print-hz",
                                   "0",
                                   "--config",
                                   std::string(KRHR_SOURCE_DIR) + "/config/robot.json"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

inline krhr::test::HttpResult api_get(unsigned short port, const std::string& target) {
  return krhr::test::http_request(port, krhr::test::http::verb::get, target);
}

// Polls `done` every 100 ms until it holds; false after `timeout`.
template <typename Done>
bool eventually(Done done, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return true;
}

}  // namespace krhr::app::test
