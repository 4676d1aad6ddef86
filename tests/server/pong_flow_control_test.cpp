// The ping/pong flow control shared by /ws and /foxglove: a bounded window of unconfirmed
// items, a ping every few, and only pongs carrying a count we sent confirm anything.
#include <gtest/gtest.h>

#include <string>

#include "server/net/pong_flow_control.hpp"

namespace krhr::server {
namespace {

std::string text(const boost::beast::websocket::ping_data& p) {
  return std::string(p.data(), p.size());
}

TEST(PongFlowControl, AClientThatNeverAnswersGetsAtMostTheWindow) {
  PongFlowControl flow;
  std::uint64_t written = 0;
  for (int i = 0; i < 1000 && flow.may_write(); ++i) {
    if (flow.ping_due()) (void)flow.next_ping();
    flow.wrote();
    ++written;
  }
  EXPECT_EQ(written, PongFlowControl::kWindow);
  EXPECT_FALSE(flow.may_write());
  EXPECT_TRUE(flow.ping_due()) << "the last items need a ping behind them";
  EXPECT_EQ(text(flow.next_ping()), std::to_string(PongFlowControl::kWindow));
  EXPECT_FALSE(flow.ping_due());
}

TEST(PongFlowControl, APingFollowsEveryFewItemsAndItsPongOpensTheWindow) {
  PongFlowControl flow;
  for (std::uint64_t i = 0; i < PongFlowControl::kPingEvery; ++i) {
    EXPECT_FALSE(flow.ping_due());
    flow.wrote();
  }
  ASSERT_TRUE(flow.ping_due());
  const std::string payload = text(flow.next_ping());
  EXPECT_EQ(payload, std::to_string(PongFlowControl::kPingEvery));
  for (std::uint64_t i = PongFlowControl::kPingEvery; i < PongFlowControl::kWindow; ++i)
    flow.wrote();
  EXPECT_FALSE(flow.may_write());
  EXPECT_TRUE(flow.on_pong(payload));
  EXPECT_TRUE(flow.may_write()) << "4 confirmed: 12 unconfirmed of 16";
  EXPECT_FALSE(flow.on_pong(payload)) << "the same count twice confirms nothing new";
}

TEST(PongFlowControl, PongsWeDidNotSendConfirmNothing) {
  PongFlowControl flow;
  for (std::uint64_t i = 0; i < PongFlowControl::kWindow; ++i)
    flow.wrote();
  (void)flow.next_ping();  // "16"
  for (const char* bad : {"", "17", "abc", "8x", "-1", " 8"})
    EXPECT_FALSE(flow.on_pong(bad)) << "'" << bad << "'";
  EXPECT_FALSE(flow.may_write());
  EXPECT_TRUE(flow.on_pong("8")) << "any count up to the latest ping";
  EXPECT_TRUE(flow.may_write());
}

}  // namespace
}  // namespace krhr::server
