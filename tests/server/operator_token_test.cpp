// The operator token against the live server: how a WebSocket presents it, what a wrong one
// reveals (nothing: it is a viewer like a client without one), how guessing is slowed per
// address over the WebSocket and REST, and that the reports name the address, never a token.
#include <gtest/gtest.h>

#include <mutex>
#include <thread>
#include <vector>

#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/support/eventually.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;

// A station whose guard allows 3 free wrong tokens, then `wait`, doubling; its log kept.
// Checks of the waiting state use a wait far longer than any stall of the machine.
struct GuardedStation {
  explicit GuardedStation(std::chrono::milliseconds wait) : live(config(wait)) {}
  server::ServerConfig config(std::chrono::milliseconds wait) {
    server::ServerConfig c;
    c.auth_throttle.free_failures = 3;
    c.auth_throttle.first_wait = wait;
    c.log = [this](std::string_view line) {
      std::lock_guard lock(mutex);
      lines.emplace_back(line);
    };
    return c;
  }
  std::vector<std::string> log_lines() {
    std::lock_guard lock(mutex);
    return lines;
  }
  std::mutex mutex;
  std::vector<std::string> lines;
  LiveStation live;
};

std::string role_with(unsigned short port, const std::string& target,
                      std::vector<std::pair<std::string, std::string>> headers = {}) {
  WsClient c(port);
  c.request_headers = std::move(headers);
  if (c.connect(target) != 101) return "no connection";
  const auto hello = c.read_type("hello");
  return hello ? (*hello)["role"].get<std::string>() : "no hello";
}

TEST(OperatorToken, TravelsInTheSubprotocolOrTheBearerHeaderOfTheUpgrade) {
  LiveStation live;
  WsClient page(live.port());
  page.request_headers = {
      {"Sec-WebSocket-Protocol", std::string("krhr, krhr.token.") + kTestToken}};
  ASSERT_EQ(page.connect("/ws"), 101);
  EXPECT_EQ(page.read_type("hello").value()["role"], "operator");
  // The answer names `krhr`, never the token's entry (a browser requires one it offered).
  EXPECT_EQ(page.response_header(http::field::sec_websocket_protocol), "krhr");
  page.close(websocket::close_code::normal);

  EXPECT_EQ(role_with(live.port(), "/ws", {{"Authorization", std::string("Bearer ") + kTestToken}}),
            "operator");
  // A client offering no subprotocol gets none in the answer.
  WsClient plain(live.port());
  ASSERT_EQ(plain.connect("/ws"), 101);
  EXPECT_EQ(plain.response_header(http::field::sec_websocket_protocol), std::nullopt);
}

TEST(OperatorToken, AWrongTokenLooksExactlyLikeNoToken) {
  LiveStation live;
  auto session = [&](std::vector<std::pair<std::string, std::string>> headers) {
    WsClient c(live.port());
    c.request_headers = std::move(headers);
    EXPECT_EQ(c.connect("/ws"), 101);
    std::vector<json> seen;
    const auto hello = c.read_type("hello");
    if (hello) seen.push_back(*hello);
    for (const std::string name : {"gripper", "take_control"}) {
      if (auto e =
              c.command(1, name, name == "gripper" ? json{{"action", "open"}} : json::object())) {
        seen.push_back(*e);
      }
    }
    return seen;
  };
  const auto none = session({});
  const auto wrong =
      session({{"Sec-WebSocket-Protocol", "krhr, krhr.token.0123456789abcdef0123456789abcdee"}});
  ASSERT_EQ(none.size(), 3U);
  ASSERT_EQ(wrong.size(), 3U);
  EXPECT_EQ(none[0]["role"], "viewer");
  for (std::size_t i = 0; i < none.size(); ++i)
    EXPECT_EQ(none[i], wrong[i]) << i;
}

TEST(OperatorToken, GuessesOverTheWebSocketAreSlowedPerAddressAndReportedWithIt) {
  GuardedStation g(std::chrono::seconds(60));
  const unsigned short port = g.live.port();
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(role_with(port, "/ws?token=guess" + std::to_string(i)), "viewer");
  // The address must wait: the right token is not even compared, the client is a viewer.
  EXPECT_EQ(role_with(port, g.live.operator_path()), "viewer");
  // Another address is not affected.
  WsClient other(port);
  other.source_address = "127.0.0.2";
  ASSERT_EQ(other.connect(g.live.operator_path()), 101);
  EXPECT_EQ(other.read_type("hello").value()["role"], "operator");
  other.close(websocket::close_code::normal);

  std::vector<std::string> failures;
  for (const std::string& line : g.log_lines()) {
    EXPECT_EQ(line.find(kTestToken), std::string::npos) << line;
    EXPECT_EQ(line.find("guess"), std::string::npos) << line;
    if (line.starts_with("wrong operator token")) failures.push_back(line);
  }
  ASSERT_EQ(failures.size(), 3U);
  EXPECT_NE(failures[0].find("from 127.0.0.1 (WebSocket /ws), failure 1"), std::string::npos)
      << failures[0];
  EXPECT_NE(failures[2].find("not checked for the next 60 s"), std::string::npos) << failures[2];
  const auto c = g.live.server->counters();
  EXPECT_EQ(c.auth_failures, 3U);
  EXPECT_EQ(c.auth_throttled, 1U);

  // With a short wait: after it, the right token is checked again.
  GuardedStation quick(std::chrono::milliseconds(200));
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(role_with(quick.live.port(), "/ws?token=guess"), "viewer");
  // After the wait, the right token is checked again.
  EXPECT_TRUE(eventually(
      [&] { return role_with(quick.live.port(), quick.live.operator_path()) == "operator"; }));
}

HttpResult put_param(unsigned short port, const std::string& token) {
  return http_request(port, http::verb::put, "/api/params/hold_damping", R"({"value": 0.3})",
                      {{"Authorization", "Bearer " + token}});
}

TEST(OperatorToken, GuessesOverRestAreSlowedWith429AndRetryAfter) {
  GuardedStation g(std::chrono::seconds(60));
  const unsigned short port = g.live.port();
  auto put = [&](const std::string& token) { return put_param(port, token); };
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(put("guess").status, 403);
  const HttpResult held = put(kTestToken);  // not compared while the address waits
  EXPECT_EQ(held.status, 429);
  EXPECT_EQ(held.json()["error"], "throttled");
  const int retry_after = std::stoi(held.headers.at("Retry-After"));
  EXPECT_GE(retry_after, 1);
  EXPECT_LE(retry_after, 60);
  // Reads never look at the token: they are not slowed.
  EXPECT_EQ(
      http_request(port, http::verb::get, "/api/params", "", {{"Authorization", "Bearer guess"}})
          .status,
      200);
  int reported = 0;
  for (const std::string& line : g.log_lines()) {
    if (line.find("wrong operator token from 127.0.0.1 (REST PUT /api/params/hold_damping)") !=
        std::string::npos) {
      ++reported;
    }
  }
  EXPECT_EQ(reported, 3);

  GuardedStation quick(std::chrono::milliseconds(200));
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(put_param(quick.live.port(), "guess").status, 403);
  // Once the wait is over the right token is taken again: the write goes on to the lease check
  // (409 not_operator: nobody here holds the lease), no longer 429.
  EXPECT_TRUE(eventually([&] {
    const HttpResult r = put_param(quick.live.port(), kTestToken);
    return r.status == 409 && r.json()["error"] == "not_operator";
  }));
}

}  // namespace
}  // namespace krhr::test
