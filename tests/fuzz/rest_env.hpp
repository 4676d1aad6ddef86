#pragma once

// The REST routes of the station without a network: the router with the status/params routes
// (over a fake control thread), the session and program routes (over a real SQLite store seeded
// with two sessions and a program) and the kinematics route. A request goes in whole and its
// complete answer comes back, in the calling thread.

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace krhr::fuzz {

inline constexpr const char* kRestToken = "fuzz-operator-token";

struct RestAnswer {
  int status = 0;
  std::map<std::string, std::string> headers;
  std::string body;  // streamed bodies joined
  bool streamed = false;
};

class RestEnv {
 public:
  RestEnv();
  ~RestEnv();
  RestEnv(const RestEnv&) = delete;
  RestEnv& operator=(const RestEnv&) = delete;

  // Dispatches as server/net/http_session.cpp does: route, 405 with Allow, 404 for /api/.
  // Nothing for a path outside /api and /metrics (static files are not part of this).
  std::optional<RestAnswer> request(
      const boost::beast::http::request<boost::beast::http::string_body>& req);

  // Back to the seeded store (after a request that may have changed it), so that every input
  // sees the same state and a failure reproduces from its input alone.
  void reset();

 private:
  struct Routes;
  std::filesystem::path folder_;
  std::filesystem::path pristine_db_;
  std::filesystem::path db_;
  std::unique_ptr<Routes> routes_;
};

// One environment per process (the store is created at the first use).
RestEnv& rest_env();

}  // namespace krhr::fuzz
