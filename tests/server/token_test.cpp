#include "server/api/token.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace krhr::server {
namespace {

TEST(Token, IsThirtyTwoHexDigitsAndDiffersPerCall) {
  const std::string a = random_token();
  const std::string b = random_token();
  EXPECT_EQ(a.size(), 32U);  // 128 bits
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

TEST(Token, ComparesWholeStringsOnly) {
  EXPECT_TRUE(tokens_equal("abc123", "abc123"));
  EXPECT_FALSE(tokens_equal("abc123", "abc124"));
  EXPECT_FALSE(tokens_equal("abc123", "abc12"));
  EXPECT_FALSE(tokens_equal("abc123", "abc1234"));
  EXPECT_FALSE(tokens_equal("abc123", ""));
  EXPECT_FALSE(tokens_equal("", ""));
}

using namespace std::chrono_literals;

TEST(TokenProblem, AcceptsGeneratedTokensAndRefusesWeakOnesSayingHowToMakeOne) {
  EXPECT_FALSE(token_problem(random_token()));
  EXPECT_FALSE(token_problem("0123456789abcdef0123456789ABCDEF"));  // 32 hex digits: 128 bits
  EXPECT_FALSE(token_problem("Zx8_q-T3.mP~4rW9kLb2Yc"));            // 22 others: 132 bits
  struct Case {
    std::string token;
    const char* says;
  };
  for (const Case& c : {
           Case{"", "empty"},
           Case{"x", "at least 128 bits: this one has 1 characters"},
           Case{"0123456789abcdef0123456789abcde", "31 characters (124 bits"},
           Case{"Zx8_q-T3.mP~4rW9kLb2Y", "21 characters (126 bits"},
           Case{std::string(kUnitPlaceholderToken), "placeholder of the systemd unit"},
           Case{"CHANGEME-0123456789abcdefghijk", "placeholder"},
           Case{"0123456789abcdef0123456789abcdef/", "not '/' at position 33"},
           Case{"0123456789 abcdef0123456789abcdef", "not ' ' at position 11"},
           Case{std::string(40, 'a'), "too few characters (1 different)"},
           Case{"abababababababababababababababab", "(2 different)"},
       }) {
    const auto problem = token_problem(c.token);
    ASSERT_TRUE(problem) << c.token;
    EXPECT_NE(problem->find(c.says), std::string::npos) << c.token << ": " << *problem;
    EXPECT_NE(problem->find("krhr token"), std::string::npos) << *problem;
    EXPECT_NE(problem->find("openssl rand -hex 16"), std::string::npos) << *problem;
  }
}

HttpRequest upgrade_request(std::string target) {
  HttpRequest req{http::verb::get, std::move(target), 11};
  req.set(http::field::host, "127.0.0.1");
  return req;
}

TEST(BearerToken, IsTheValueAfterTheBearerSchemeAndChecksAgainstTheOperatorToken) {
  HttpRequest req = upgrade_request("/api/params/x");
  EXPECT_FALSE(bearer_token(req));
  EXPECT_EQ(check_bearer(req, "secret"), BearerCheck::kMissing);
  req.set(http::field::authorization, "Basic c2VjcmV0");
  EXPECT_EQ(check_bearer(req, "secret"), BearerCheck::kMissing);
  req.set(http::field::authorization, "Bearer ");
  EXPECT_EQ(check_bearer(req, "secret"), BearerCheck::kMissing);
  req.set(http::field::authorization, "Bearer guess");
  EXPECT_EQ(bearer_token(req).value(), "guess");
  EXPECT_EQ(check_bearer(req, "secret"), BearerCheck::kWrong);
  req.set(http::field::authorization, "Bearer secret");
  EXPECT_EQ(check_bearer(req, "secret"), BearerCheck::kOk);
}

TEST(UpgradeToken, ComesFromTheSubprotocolThenTheBearerHeaderThenTheQuery) {
  HttpRequest req = upgrade_request("/ws?token=from-query");
  EXPECT_EQ(presented_upgrade_token(req), "from-query");
  EXPECT_FALSE(offers_ws_protocol(req));
  req.set(http::field::authorization, "Bearer from-header");
  EXPECT_EQ(presented_upgrade_token(req), "from-header");
  req.set(http::field::sec_websocket_protocol, "other, krhr ,krhr.token.from-protocol");
  EXPECT_EQ(presented_upgrade_token(req), "from-protocol");
  EXPECT_TRUE(offers_ws_protocol(req));
  req.set(http::field::sec_websocket_protocol, "krhrx, krhr.token");
  EXPECT_FALSE(offers_ws_protocol(req));
  EXPECT_EQ(presented_upgrade_token(req), "from-header");
  EXPECT_EQ(presented_upgrade_token(upgrade_request("/ws")), "");
}

// Waits far longer than any stall of the machine, unless a test asks for a short one.
struct AuthFixture {
  explicit AuthFixture(std::chrono::milliseconds wait = 60s)
      : auth("0123456789abcdef0123456789abcdef", ThrottlePolicy{3, wait, 600s, 900s, 64},
             [this](std::string_view line) { reports.emplace_back(line); }) {}
  std::vector<std::string> reports;
  OperatorAuth auth;
  const boost::asio::ip::address peer = boost::asio::ip::make_address("192.0.2.7");
};

TEST(OperatorAuth, RefusesAnUnacceptableToken) {
  EXPECT_THROW(OperatorAuth("short", {}, nullptr), std::invalid_argument);
  EXPECT_THROW(OperatorAuth(std::string(kUnitPlaceholderToken), {}, nullptr),
               std::invalid_argument);
}

TEST(OperatorAuth, SlowsWrongGuessesPerAddressAndReportsEachWithTheAddressButNeverTheToken) {
  AuthFixture f;
  const std::string right = f.auth.token();
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(f.auth.verify("guess-" + std::to_string(i), f.peer, "WebSocket /ws").verdict,
              AuthVerdict::kWrong);
  }
  // Now the address waits: even the right token is not compared (guessing learns nothing).
  const AuthResult held = f.auth.verify(right, f.peer, "WebSocket /ws");
  EXPECT_EQ(held.verdict, AuthVerdict::kThrottled);
  EXPECT_GT(held.retry_after, 0ms);
  EXPECT_LE(held.retry_after, 60s);
  // Another address is not slowed down by it.
  EXPECT_EQ(f.auth.verify(right, boost::asio::ip::make_address("192.0.2.8"), "x").verdict,
            AuthVerdict::kOperator);
  ASSERT_EQ(f.reports.size(), 3U);
  for (const std::string& r : f.reports) {
    EXPECT_NE(r.find("wrong operator token from 192.0.2.7 (WebSocket /ws)"), std::string::npos)
        << r;
    EXPECT_EQ(r.find("guess"), std::string::npos) << r;
    EXPECT_EQ(r.find(right), std::string::npos) << r;
  }
  EXPECT_NE(f.reports.back().find("failure 3 from this address"), std::string::npos);
  EXPECT_NE(f.reports.back().find("not checked for the next 60 s"), std::string::npos);
  const AuthCounters c = f.auth.counters();
  EXPECT_EQ(c.failures, 3U);
  EXPECT_EQ(c.throttled, 1U);
}

TEST(OperatorAuth, AfterTheWaitTheRightTokenIsCheckedAgainAndClearsTheAddress) {
  AuthFixture f(100ms);
  for (int i = 0; i < 3; ++i)
    (void)f.auth.verify("guess", f.peer, "WebSocket /ws");
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  AuthVerdict v = AuthVerdict::kThrottled;
  while (v == AuthVerdict::kThrottled && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    v = f.auth.verify(f.auth.token(), f.peer, "WebSocket /ws").verdict;
  }
  EXPECT_EQ(v, AuthVerdict::kOperator);
  EXPECT_EQ(f.auth.verify("guess", f.peer, "REST PUT /api/params/x").verdict, AuthVerdict::kWrong);
  EXPECT_NE(f.reports.back().find("failure 1 from this address"), std::string::npos);
}

TEST(OperatorAuth, NoTokenIsNeitherCountedNorReported) {
  AuthFixture f;
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(f.auth.verify("", f.peer, "WebSocket /ws").verdict, AuthVerdict::kWrong);
  EXPECT_EQ(f.auth.counters().failures, 0U);
  EXPECT_TRUE(f.reports.empty());
  EXPECT_EQ(f.auth.verify(f.auth.token(), f.peer, "x").verdict, AuthVerdict::kOperator);
}

TEST(OperatorAuth, ReportsAtMostSixtyFailuresAMinuteAndSumsUpTheRest) {
  AuthFixture f;
  for (int i = 0; i < 100; ++i) {
    const auto peer = boost::asio::ip::make_address_v4(0xC0000200U + static_cast<unsigned>(i));
    (void)f.auth.verify("guess", peer, "WebSocket /ws");
  }
  EXPECT_EQ(f.auth.counters().failures, 100U);
  EXPECT_EQ(f.reports.size(), static_cast<std::size_t>(OperatorAuth::kReportsPerMinute));
}

}  // namespace
}  // namespace krhr::server
