// /foxglove against a live simulated station, over a Beast client: the subprotocol handshake,
// Server Info and the advertisement of the MCAP export's channels, Message Data with the
// subscription id and the session clock, events and parameter changes, unsubscribing, and a
// Status answer to everything a streaming-only server does not do.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "server/export/channels.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;
constexpr std::int64_t kSessionStart = 1'714'564'800'123'000'000;  // 2024-05-01T12:00:00.123Z

server::ServerConfig with_session_start() {
  server::ServerConfig c;
  c.session_start_unix_ns = kSessionStart;
  return c;
}

struct MessageData {
  std::uint32_t subscription = 0;
  std::uint64_t timestamp_ns = 0;
  json payload;
};

class FoxgloveClient {
 public:
  explicit FoxgloveClient(unsigned short port) : ws(port) {
    ws.request_headers.emplace_back("Sec-WebSocket-Protocol", "foxglove.websocket.v1");
  }
  int connect() { return ws.connect("/foxglove"); }

  // The next text message (a JSON op), skipping binary ones.
  std::optional<json> next_op(std::chrono::milliseconds timeout = 5000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = ws.read_text(left(deadline));
      if (!m) return std::nullopt;
      if (!ws.got_binary()) return json::parse(*m);
    }
    return std::nullopt;
  }
  // The next Message Data, skipping text messages.
  std::optional<MessageData> next_data(std::chrono::milliseconds timeout = 5000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      auto m = ws.read_text(left(deadline));
      if (!m) return std::nullopt;
      if (!ws.got_binary()) continue;
      EXPECT_GE(m->size(), 13u);
      EXPECT_EQ(static_cast<unsigned char>((*m)[0]), 0x01);
      MessageData d;
      for (int i = 0; i < 4; ++i)
        d.subscription |= static_cast<std::uint32_t>(static_cast<unsigned char>((*m)[1 + i]))
                          << (8 * i);
      for (int i = 0; i < 8; ++i)
        d.timestamp_ns |= static_cast<std::uint64_t>(static_cast<unsigned char>((*m)[5 + i]))
                          << (8 * i);
      d.payload = json::parse(m->substr(13));
      return d;
    }
    return std::nullopt;
  }
  void send(const json& message) { ws.send_text(message.dump()); }
  std::uint32_t channel(const std::string& topic) const {
    for (const auto& c : channels) {
      if (c["topic"] == topic) return c["id"].get<std::uint32_t>();
    }
    ADD_FAILURE() << "no channel " << topic;
    return 0;
  }
  // Opens the connection and reads Server Info and the advertisement.
  void open() {
    ASSERT_EQ(connect(), 101);
    server_info = next_op().value_or(json());
    const json advertise = next_op().value_or(json());
    ASSERT_EQ(advertise["op"], "advertise");
    channels = advertise["channels"];
  }

  WsClient ws;
  json server_info;
  json channels;

 private:
  static std::chrono::milliseconds left(std::chrono::steady_clock::time_point deadline) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::max(
        deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration(0)));
  }
};

TEST(FoxgloveStream, TheHandshakeSelectsTheSubprotocolAndTheExportsChannelsAreAdvertised) {
  LiveStation live(with_session_start());
  FoxgloveClient c(live.port());
  c.open();
  const auto protocol = c.ws.response_header(http::field::sec_websocket_protocol);
  ASSERT_TRUE(protocol);
  EXPECT_EQ(*protocol, "foxglove.websocket.v1");
  EXPECT_EQ(c.server_info["op"], "serverInfo");
  EXPECT_TRUE(c.server_info["capabilities"].empty());
  EXPECT_EQ(c.server_info["metadata"]["session_start_ns"], std::to_string(kSessionStart));

  const exporting::ChannelSet all;
  ASSERT_EQ(c.channels.size(), all.channels().size());
  for (std::size_t i = 0; i < all.channels().size(); ++i) {
    const json& a = c.channels[i];
    EXPECT_EQ(a["id"], i + 1);
    EXPECT_EQ(a["topic"], all.channels()[i].def->topic);
    EXPECT_EQ(a["schemaName"], all.channels()[i].def->schema_name);
    EXPECT_EQ(a["schema"], all.channels()[i].schema);
    EXPECT_EQ(a["encoding"], "json");
    EXPECT_EQ(a["schemaEncoding"], "jsonschema");
  }
}

TEST(FoxgloveStream, ASubscriptionStreamsItsChannelOnlyStampedWithTheSessionClock) {
  LiveStation live(with_session_start());
  FoxgloveClient c(live.port());
  c.open();
  c.send({{"op", "subscribe"},
          {"subscriptions", {{{"id", 7}, {"channelId", c.channel("/krhr/joints")}}}}});
  double last_t = -1;
  for (int i = 0; i < 20; ++i) {
    const auto d = c.next_data();
    ASSERT_TRUE(d);
    EXPECT_EQ(d->subscription, 7u);
    const double t = d->payload["t"].get<double>();
    EXPECT_GT(t, last_t) << "a tick never repeats a sample";
    last_t = t;
    EXPECT_EQ(d->timestamp_ns, exporting::session_time_ns(kSessionStart, t));
    EXPECT_EQ(d->payload["theta"].size(), 9u);
    EXPECT_EQ(d->payload["torque"].size(), 9u);
  }
}

TEST(FoxgloveStream, ParameterChangesAndEventsArriveOnTheirChannels) {
  LiveStation live(with_session_start());
  FoxgloveClient c(live.port());
  c.open();
  const auto params = c.channel("/krhr/params");
  const auto events = c.channel("/krhr/events");
  c.send({{"op", "subscribe"},
          {"subscriptions",
           {{{"id", 1}, {"channelId", params}}, {{"id", 2}, {"channelId", events}}}}});
  WsClient op(live.port());
  ASSERT_EQ(op.connect(live.operator_path()), 101);
  ASSERT_TRUE(op.read_type("hello"));
  const auto ack = op.command(1, "set_param", {{"name", "guide_damping_linear"}, {"value", 7.5}});
  ASSERT_TRUE(ack && (*ack)["type"] == "ack") << (ack ? ack->dump() : "no reply");
  bool got_param = false, got_event = false;
  for (int i = 0; i < 50 && !(got_param && got_event); ++i) {
    const auto d = c.next_data(10s);
    ASSERT_TRUE(d);
    if (d->subscription == 1) {
      EXPECT_EQ(d->payload["name"], "guide_damping_linear");
      EXPECT_EQ(d->payload["new_value"].get<double>(), 7.5);
      EXPECT_EQ(d->payload["role"], "operator");
      got_param = true;
    } else if (d->subscription == 2 && d->payload["kind"] == "param_change") {
      got_event = true;
    }
  }
  EXPECT_TRUE(got_param && got_event);
}

TEST(FoxgloveStream, UnsubscribingStopsTheStream) {
  LiveStation live;
  FoxgloveClient c(live.port());
  c.open();
  c.send({{"op", "subscribe"},
          {"subscriptions", {{{"id", 3}, {"channelId", c.channel("/krhr/pose")}}}}});
  ASSERT_TRUE(c.next_data());
  c.send({{"op", "unsubscribe"}, {"subscriptionIds", {3}}});
  // What was in flight drains; then nothing more (generous: the machine stalls).
  int drained = 0;
  while (c.next_data(1500ms))
    ASSERT_LT(++drained, 200);
  EXPECT_FALSE(c.next_data(1000ms));
}

TEST(FoxgloveStream, WhatAStreamingServerDoesNotDoIsAnsweredWithAStatus) {
  LiveStation live;
  FoxgloveClient c(live.port());
  c.open();
  const auto status_after = [&](const std::string& text) {
    c.ws.send_text(text);
    return c.next_op().value_or(json());
  };
  const auto joints = c.channel("/krhr/joints");
  json s = status_after(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]})");
  EXPECT_EQ(s["op"], "status");
  EXPECT_EQ(s["level"], 2);
  EXPECT_NE(s["message"].get<std::string>().find("no channel 999"), std::string::npos);
  c.send({{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", joints}}}}});
  s = status_after(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":2}]})");
  EXPECT_NE(s["message"].get<std::string>().find("id 1 is in use"), std::string::npos) << s;
  s = status_after(
      json{{"op", "subscribe"}, {"subscriptions", {{{"id", 2}, {"channelId", joints}}}}}.dump());
  EXPECT_NE(s["message"].get<std::string>().find("already subscribed"), std::string::npos) << s;
  s = status_after(R"({"op":"setParameters","parameters":[{"name":"torque_limit","value":2}]})");
  EXPECT_EQ(s["level"], 1);
  EXPECT_NE(s["message"].get<std::string>().find("streams only"), std::string::npos) << s;
  s = status_after("not json");
  EXPECT_EQ(s["level"], 2);
  c.ws.send_binary(std::string("\x01\x01\0\0\0{}", 7));
  s = c.next_op().value_or(json());
  EXPECT_NE(s["message"].get<std::string>().find("only streams"), std::string::npos) << s;
  s = status_after(R"({"op":"unsubscribe","subscriptionIds":[42]})");
  EXPECT_EQ(s["level"], 1);
  EXPECT_TRUE(c.next_data()) << "the subscription made above still streams";
}

TEST(FoxgloveStream, TheSubprotocolIsRequiredAndPlainRequestsAreTold) {
  LiveStation live;
  WsClient without(live.port());
  EXPECT_EQ(without.connect("/foxglove"), 400);
  EXPECT_EQ(http_request(live.port(), http::verb::get, "/foxglove").status, 426);
  FoxgloveClient foreign(live.port());
  EXPECT_EQ(foreign.ws.connect("/foxglove", std::nullopt, "http://evil.example"), 403);
}

}  // namespace
}  // namespace krhr::test
