// The budget of the heavy reads: slots and bytes admitted up to their limits, given back when
// the last copy of a ticket goes (a response sent, or its connection gone).
#include "server/api/response_budget.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace krhr::server {
namespace {

TEST(ResponseBudget, AdmitsUpToItsLimitsAndTakesBackWhatATicketHeld) {
  ResponseBudget budget(2, 1000);
  auto a = budget.admit();
  auto b = budget.admit();
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(budget.admit()) << "a third request at once";
  EXPECT_TRUE(budget.reserve(a, 600));
  EXPECT_FALSE(budget.reserve(b, 500)) << "1100 bytes do not fit 1000";
  EXPECT_TRUE(budget.reserve(b, 400));
  EXPECT_EQ(budget.usage().bytes, 1000u);
  EXPECT_EQ(budget.usage().refused, 2u);
  auto copy = a;
  a.reset();
  EXPECT_EQ(budget.usage().requests, 2u) << "a copy still holds it";
  copy.reset();
  EXPECT_EQ(budget.usage().requests, 1u);
  EXPECT_EQ(budget.usage().bytes, 400u);
  EXPECT_TRUE(budget.admit());
}

TEST(ResponseBudget, AStreamedBodyArrivesWholeInPiecesAndFreesItsShareAtTheEnd) {
  ResponseBudget budget(1, 1 << 20);
  auto ticket = budget.admit();
  std::string body;
  for (int i = 0; i < 1000; ++i)
    body += "{\"i\":" + std::to_string(i) + "},";
  ASSERT_TRUE(budget.reserve(ticket, body.size()));
  HttpRequest head{http::verb::get, "/x", 11};
  StreamedResponse res = streamed_json(head, http::status::ok, body, std::move(ticket), 1000);
  EXPECT_EQ(res.head.result(), http::status::ok);
  EXPECT_EQ(res.head[http::field::content_type], "application/json");
  std::string got;
  bool more = true;
  int pieces = 0;
  while (more) {
    res.next([&](std::string piece, bool m, bool ok) {
      EXPECT_TRUE(ok);
      EXPECT_LE(piece.size(), 1000u);
      got += piece;
      more = m;
    });
    ++pieces;
    ASSERT_LT(pieces, 100);
  }
  EXPECT_EQ(got, body);
  EXPECT_EQ(pieces, static_cast<int>((body.size() + 999) / 1000));
  EXPECT_EQ(budget.usage().requests, 0u) << "freed with the last piece";
  EXPECT_EQ(budget.usage().bytes, 0u);
}

}  // namespace
}  // namespace krhr::server
