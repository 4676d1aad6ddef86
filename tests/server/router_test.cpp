#include "server/api/router.hpp"

#include <gtest/gtest.h>

namespace krhr::server {
namespace {

TEST(Router, MatchesLiteralAndCapturedSegments) {
  Router r;
  r.add(http::verb::get, "/api/params", [](const HttpRequest&, const PathParams&, Reply) {});
  r.add(http::verb::put, "/api/params/{name}", [](const HttpRequest&, const PathParams&, Reply) {});
  EXPECT_EQ(r.find(http::verb::get, "/api/params").match, Router::Match::kFound);
  const auto put = r.find(http::verb::put, "/api/params/torque%5Flimit");
  ASSERT_EQ(put.match, Router::Match::kFound);
  EXPECT_EQ(put.params.at(0).first, "name");
  EXPECT_EQ(put.params.at(0).second, "torque_limit");
  const auto wrong = r.find(http::verb::post, "/api/params");
  EXPECT_EQ(wrong.match, Router::Match::kWrongMethod);
  EXPECT_EQ(wrong.allow, "GET");
  EXPECT_EQ(r.find(http::verb::get, "/api/other").match, Router::Match::kNoPath);
}

TEST(Router, ReadsQueryValues) {
  EXPECT_EQ(query_value("/ws?a=1&token=x%2By&b", "token"), "x+y");
  EXPECT_EQ(query_value("/ws?token=a+b", "token"), "a b");
  EXPECT_EQ(query_value("/ws", "token"), "");
  EXPECT_EQ(target_path("/ws?token=1"), "/ws");
}

}  // namespace
}  // namespace krhr::server
