// One authority over the robot (issue 13): a REST write that changes the robot's behaviour
// needs the operator lease, not only the token, and is refused naming the lease holder; the
// same floors apply to REST and WebSocket writes (a parameter that would let the platform fall
// is refused while the drives are enabled, whatever its spelling: 0, -0.0, 1e-400).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "tests/server/json_schema_check.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;

std::map<std::string, std::string> operator_headers(const std::string& lease = "") {
  std::map<std::string, std::string> h = {{"Authorization", std::string("Bearer ") + kTestToken}};
  if (!lease.empty()) h["X-Krhr-Lease"] = lease;
  return h;
}

HttpResult put_param(unsigned short port, const std::string& name, const std::string& value,
                     const std::map<std::string, std::string>& headers) {
  return http_request(port, http::verb::put, "/api/params/" + name, R"({"value":)" + value + "}",
                      headers);
}

double param_value(unsigned short port, const std::string& name) {
  for (const auto& p : http_request(port, http::verb::get, "/api/params").json()) {
    if (p["name"] == name) return p["value"].get<double>();
  }
  return -1;
}

TEST(OperatorAuthority, RestWritesNeedTheLeaseAndARefusalNamesItsHolder) {
  LiveStation live;
  const unsigned short port = live.port();
  // Nobody holds the lease: the token alone does not do.
  auto r = put_param(port, "torque_limit", "0.9", operator_headers());
  EXPECT_EQ(r.status, 409) << r.body;
  EXPECT_EQ(r.json()["error"], "not_operator");
  EXPECT_NE(r.json()["message"].get<std::string>().find("nobody holds it"), std::string::npos);

  // Client A connects with the token and gets the lease, and its key (only it).
  WsClient a(port);
  ASSERT_EQ(a.connect(live.operator_path()), 101);
  const auto hello_a = a.read_type("hello");
  ASSERT_TRUE(hello_a);
  EXPECT_EQ(message_violation(*hello_a), "");
  ASSERT_EQ((*hello_a)["role"], "operator");
  ASSERT_TRUE((*hello_a)["lease"].is_string());
  const std::string key_a = (*hello_a)["lease"];
  EXPECT_GE(key_a.size(), 32u);
  const auto clients = http_request(port, http::verb::get, "/api/status").json()["clients"];
  const std::uint64_t id_a = clients["operator"].get<std::uint64_t>();

  // Client B has the token too, but not the lease: a viewer, without a key.
  WsClient b(port);
  ASSERT_EQ(b.connect(live.operator_path()), 101);
  const auto hello_b = b.read_type("hello");
  ASSERT_TRUE(hello_b);
  EXPECT_EQ((*hello_b)["role"], "viewer");
  EXPECT_TRUE((*hello_b)["lease"].is_null());

  // B's REST writes are refused naming A (with or without a made-up key); nothing changes.
  for (const std::string& key : {std::string(), std::string("0123456789abcdef0123456789abcdef")}) {
    r = put_param(port, "torque_limit", "0.9", operator_headers(key));
    EXPECT_EQ(r.status, 409) << r.body;
    const json body = r.json();
    EXPECT_EQ(body["error"], "not_operator");
    EXPECT_EQ(body["holder"]["client"], id_a);
    EXPECT_NE(body["message"].get<std::string>().find("client " + std::to_string(id_a)),
              std::string::npos)
        << body.dump();
  }
  EXPECT_DOUBLE_EQ(param_value(port, "torque_limit"), 1.0);
  // Without the token it is still 401, with a wrong one 403: the token comes first.
  EXPECT_EQ(put_param(port, "torque_limit", "0.9", {}).status, 401);
  EXPECT_EQ(put_param(port, "torque_limit", "0.9", {{"Authorization", "Bearer wrong"}}).status,
            403);

  // A's key works, with the same validation as the WebSocket.
  r = put_param(port, "torque_limit", "0.9", operator_headers(key_a));
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_DOUBLE_EQ(param_value(port, "torque_limit"), 0.9);
  EXPECT_EQ(put_param(port, "torque_limit", "7", operator_headers(key_a)).status, 400);

  // B takes control: it gets a new key, A's stops working and A is told it is a viewer.
  const auto took = b.command(1, "take_control");
  ASSERT_TRUE(took);
  EXPECT_EQ(message_violation(*took), "");
  ASSERT_TRUE((*took)["lease"].is_string());
  const std::string key_b = (*took)["lease"];
  EXPECT_NE(key_b, key_a);
  r = put_param(port, "torque_limit", "0.95", operator_headers(key_a));
  EXPECT_EQ(r.status, 409);
  EXPECT_NE(r.json()["holder"]["client"], id_a);
  EXPECT_EQ(put_param(port, "torque_limit", "0.95", operator_headers(key_b)).status, 200);
  std::optional<json> told;
  while (auto e = a.read_type("event")) {
    if ((*e)["kind"] == "lease") {
      told = e;
      break;
    }
  }
  ASSERT_TRUE(told);
  EXPECT_EQ((*told)["role"], "viewer");
  EXPECT_TRUE((*told)["lease"].is_null()) << "a viewer never sees the key";
}

TEST(OperatorAuthority, AParameterThatWouldDropThePlatformIsRefusedOverRestAndWebSocket) {
  LiveStation live;
  const unsigned short port = live.port();
  WsClient c(port);
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  const auto hello = c.read_type("hello");
  ASSERT_TRUE(hello);
  const std::string key = (*hello)["lease"];
  ASSERT_TRUE(c.read_type("state"));  // the loop runs (hold): the drives carry the robot

  // REST: 409 refused while enabled, naming the floor; the parameter keeps its value.
  for (const std::string value : {"0", "-0.0", "1e-400", "0.1"}) {
    const auto r = put_param(port, "torque_limit", value, operator_headers(key));
    EXPECT_EQ(r.status, 409) << value << ": " << r.body;
    EXPECT_EQ(r.json()["error"], "refused") << r.body;
    EXPECT_NE(r.json()["message"].get<std::string>().find("refused while the drives are enabled"),
              std::string::npos)
        << r.body;
  }
  // WebSocket: the same, sent as the client spelled it.
  int id = 10;
  for (const std::string value : {"0", "-0.0", "1e-400", "0.1"}) {
    c.send_text(R"({"type":"command","id":)" + std::to_string(++id) +
                R"(,"name":"set_param","args":{"name":"torque_limit","value":)" + value + "}}");
    const auto e = c.reply_to(static_cast<std::uint64_t>(id));
    ASSERT_TRUE(e) << value;
    EXPECT_EQ(message_violation(*e), "");
    EXPECT_EQ((*e)["type"], "error") << value << ": " << e->dump();
    EXPECT_EQ((*e)["code"], "refused") << e->dump();
    EXPECT_EQ((*e)["field"], "args.value");
  }
  EXPECT_DOUBLE_EQ(param_value(port, "torque_limit"), 1.0);
  for (const char* name : {"hold_stiffness", "guide_stiffness"}) {
    EXPECT_EQ(put_param(port, name, "0", operator_headers(key)).status, 409) << name;
  }
  EXPECT_EQ(put_param(port, "torque_rate_limit", "1", operator_headers(key)).status, 409);
  // Above the floor, fine.
  EXPECT_EQ(put_param(port, "torque_limit", "0.5", operator_headers(key)).status, 200);
}

}  // namespace
}  // namespace krhr::test
