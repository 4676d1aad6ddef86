// The server over real loopback connections, with the simulated station running in real time.
#include "server/net/station_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "server/net/websocket_session.hpp"
#include "tests/server/json_schema_check.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Control-loop timing at one moment, to show that what a client does leaves the loop alone.
struct LoopProbe {
  explicit LoopProbe(LiveStation& live)
      : live_(live), start_(live.station.channels().state.load().timing) {}
  // Overruns since construction, as a fraction of the cycles run meanwhile.
  [[nodiscard]] double overrun_share() const {
    const auto now = live_.station.channels().state.load().timing;
    const auto cycles = now.cycles - start_.cycles;
    return cycles == 0
               ? 1.0
               : static_cast<double>(now.overruns - start_.overruns) / static_cast<double>(cycles);
  }
  [[nodiscard]] std::uint64_t cycles() const {
    return live_.station.channels().state.load().timing.cycles - start_.cycles;
  }

 private:
  LiveStation& live_;
  rt::TimingSnapshot start_;
};

double param_value(unsigned short port, const std::string& name) {
  for (const auto& p : http_request(port, http::verb::get, "/api/params").json()) {
    if (p["name"] == name) return p["value"].get<double>();
  }
  return std::nan("");
}

// Five hundred states (five seconds at the default 100 Hz): each valid, in order. The rate is a
// figure: on a loaded machine the scheduler decides it, not the server.
TEST(StationServer, SendsHelloThenAStreamOfValidStatesInOrder) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  const auto hello = c.read_json();
  ASSERT_TRUE(hello);
  EXPECT_EQ(message_violation(*hello), "");
  EXPECT_EQ((*hello)["type"], "hello");
  EXPECT_EQ((*hello)["role"], "operator");
  EXPECT_TRUE((*hello)["simulated"].get<bool>());
  EXPECT_TRUE((*hello)["robot"].contains("home_p"));

  const auto first = c.read_type("state");  // the rate counts from the first state on
  ASSERT_TRUE(first);
  const auto t0 = Clock::now();
  int states = 0;
  std::uint64_t last_seq = 0;
  std::uint64_t dropped = 0;
  while (states < 500) {
    const auto m = c.read_json(30s);
    ASSERT_TRUE(m) << "no message for 30 s after " << states << " states";
    ASSERT_EQ(message_violation(*m), "") << m->dump().substr(0, 200);
    if ((*m)["type"] != "state") continue;
    ++states;
    const auto seq = (*m)["seq"].get<std::uint64_t>();
    EXPECT_GE(seq, last_seq);
    last_seq = seq;
    dropped = (*m)["dropped"].get<std::uint64_t>() - (*first)["dropped"].get<std::uint64_t>();
  }
  const double rate = states / std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("[ figures  ] state rate: %.2f Hz (%d states, %llu dropped)\n", rate, states,
              static_cast<unsigned long long>(dropped));
  EXPECT_GT(last_seq, (*first)["seq"].get<std::uint64_t>()) << "the states are new ones";
}

TEST(StationServer, AcknowledgesAParameterAndShowsItInRestAndTheNextHello) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  ASSERT_TRUE(c.read_type("hello"));
  const auto ack = c.command(11, "set_param", {{"name", "torque_limit"}, {"value", 0.8}});
  ASSERT_TRUE(ack);
  EXPECT_EQ(message_violation(*ack), "");
  EXPECT_EQ((*ack)["type"], "ack") << ack->dump();
  EXPECT_EQ((*ack)["value"], 0.8);

  const auto params = http_request(live.port(), http::verb::get, "/api/params").json();
  bool seen = false;
  for (const auto& p : params) {
    if (p["name"] == "torque_limit") {
      EXPECT_DOUBLE_EQ(p["value"].get<double>(), 0.8);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
  WsClient d(live.port());
  ASSERT_EQ(d.connect("/ws"), 101);
  const auto hello = d.read_type("hello");
  ASSERT_TRUE(hello);
  for (const auto& p : (*hello)["params"]) {
    if (p["name"] == "torque_limit") {
      EXPECT_DOUBLE_EQ(p["value"].get<double>(), 0.8);
    }
  }
  bool announced = false;
  for (const auto& e : c.events)
    announced = announced || e["kind"] == "param_change";
  while (!announced) {
    const auto e = c.read_type("event", 30s);
    if (!e) break;
    EXPECT_EQ(message_violation(*e), "");
    if ((*e)["kind"] == "param_change") {
      announced = true;
      EXPECT_EQ((*e)["name"], "torque_limit");
      EXPECT_DOUBLE_EQ((*e)["new"].get<double>(), 0.8);
    }
  }
  EXPECT_TRUE(announced) << "the parameter change is announced as an event";
}

TEST(StationServer, AParameterSetOverWebSocketShowsInTheNextStates) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  ASSERT_TRUE(c.read_type("hello"));
  const auto before = c.read_type("state");
  ASSERT_TRUE(before);
  EXPECT_DOUBLE_EQ((*before)["margins"]["warn"].get<double>(), 0.30);
  const auto ack = c.command(21, "set_param", {{"name", "margin_warn"}, {"value", 0.35}});
  ASSERT_TRUE(ack);
  ASSERT_EQ((*ack)["type"], "ack") << ack->dump();
  // A state encoded before the change may still be on its way; from the first state that shows
  // the new value on, every state does.
  int states = 0;
  int first_new = -1;
  int old_after_new = 0;
  while (states < 30) {
    const auto m = c.read_type("state", 30s);
    ASSERT_TRUE(m);
    const double warn = (*m)["margins"]["warn"].get<double>();
    if (warn == 0.35 && first_new < 0) first_new = states;
    if (first_new >= 0 && warn != 0.35) ++old_after_new;
    ++states;
  }
  ASSERT_GE(first_new, 0) << "the new value never showed in the states";
  // At most the states already on their way (the flow-control window, and the one being
  // written) predate the change.
  EXPECT_LE(first_new, static_cast<int>(server::WebSocketSession::kStateWindow) + 1);
  EXPECT_EQ(old_after_new, 0);
  EXPECT_DOUBLE_EQ(param_value(live.port(), "margin_warn"), 0.35);
}

TEST(StationServer, RefusesOutOfRangeAndWrongTypeValuesNamingTheField) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  ASSERT_TRUE(c.read_type("hello"));
  auto e = c.command(3, "set_param", {{"name", "torque_limit"}, {"value", 5}});
  ASSERT_TRUE(e);
  EXPECT_EQ(message_violation(*e), "");
  EXPECT_EQ((*e)["field"], "args.value");
  EXPECT_EQ((*e)["message"], "torque_limit must be in [0, 1.03] N m");
  e = c.command(4, "set_param", {{"name", "torque_limit"}, {"value", "high"}});
  EXPECT_EQ((*e)["field"], "args.value");
  EXPECT_EQ((*e)["code"], "invalid");
  e = c.command(5, "set_mode", {{"mode", "warp"}});
  EXPECT_EQ((*e)["field"], "args.mode");
  // The controller's own refusal comes back as an error too.
  e = c.command(6, "set_mode", {{"mode", "jog"}});
  EXPECT_EQ((*e)["type"], "error");
  EXPECT_EQ((*e)["code"], "refused");
  // Nothing changed.
  EXPECT_DOUBLE_EQ(param_value(live.port(), "torque_limit"), 1.0);
  EXPECT_EQ(c.command(7, "gripper", {{"action", "open"}}).value()["type"], "ack");
}

TEST(StationServer, TreatsAClientWithoutTheTokenAsAViewer) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect("/ws"), 101);
  EXPECT_EQ(c.read_type("hello").value()["role"], "viewer");
  for (const std::string name : {"take_control", "reset_fault"}) {
    const auto e = c.command(1, name);
    ASSERT_TRUE(e);
    EXPECT_EQ((*e)["code"], "not_operator") << name;
    EXPECT_NE((*e)["message"].get<std::string>().find("operator token"), std::string::npos)
        << "the message says how to become the operator: " << *e;
  }
  // STOP is open to everyone: a viewer's estop is acknowledged and stops the robot.
  const auto stop = c.command(2, "estop");
  ASSERT_TRUE(stop);
  EXPECT_EQ((*stop)["type"], "ack") << *stop;
  WsClient wrong(live.port());
  ASSERT_EQ(wrong.connect("/ws?token=guess"), 101);
  EXPECT_EQ(wrong.read_type("hello").value()["role"], "viewer");
}

TEST(StationServer, RefusesAForeignOriginWith403AndAForeignHostWith421) {
  LiveStation live;
  const std::string self = "127.0.0.1:" + std::to_string(live.port());
  EXPECT_EQ(WsClient(live.port()).connect("/ws", self, "http://evil.example"), 403);
  EXPECT_EQ(WsClient(live.port()).connect("/ws", "evil.example:" + std::to_string(live.port())),
            421);
  EXPECT_EQ(WsClient(live.port()).connect("/ws", self, "http://" + self), 101);
  EXPECT_EQ(WsClient(live.port()).connect("/ws", "localhost"), 101);
  EXPECT_EQ(WsClient(live.port())
                .connect("/ws", "localhost:" + std::to_string(live.port()),
                         "http://localhost:" + std::to_string(live.port())),
            101);
  EXPECT_EQ(WsClient(live.port()).connect("/elsewhere"), 404);
}

TEST(StationServer, ASecondOperatorIsAViewerUntilItTakesControl) {
  LiveStation live;
  WsClient a(live.port());
  WsClient b(live.port());
  ASSERT_EQ(a.connect(live.operator_path()), 101);
  EXPECT_EQ(a.read_type("hello").value()["role"], "operator");
  ASSERT_EQ(b.connect(live.operator_path()), 101);
  EXPECT_EQ(b.read_type("hello").value()["role"], "viewer");
  EXPECT_EQ(b.command(1, "gripper", {{"action", "close"}}).value()["code"], "not_operator");
  const auto took = b.command(2, "take_control");
  ASSERT_TRUE(took);
  EXPECT_EQ((*took)["type"], "ack");
  EXPECT_EQ((*took)["role"], "operator");
  std::optional<json> told;
  while (auto e = a.read_type("event")) {
    if ((*e)["kind"] == "lease") {
      told = e;
      break;
    }
  }
  ASSERT_TRUE(told);
  EXPECT_EQ((*told)["kind"], "lease");
  EXPECT_EQ((*told)["role"], "viewer");
  EXPECT_EQ(a.command(3, "gripper", {{"action", "close"}}).value()["code"], "not_operator");
  EXPECT_EQ(b.command(4, "gripper", {{"action", "close"}}).value()["type"], "ack");
  const auto status = http_request(live.port(), http::verb::get, "/api/status").json();
  EXPECT_EQ(status["clients"]["count"], 2);
}

TEST(StationServer, AnswersAbuseWithErrorsAndKeepsTheConnection) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  ASSERT_TRUE(c.read_type("hello"));
  auto expect_error = [&](const std::string& code) {
    const auto e = c.read_type("error");
    ASSERT_TRUE(e) << code;
    EXPECT_EQ(message_violation(*e), "");
    EXPECT_EQ((*e)["code"], code);
  };
  c.send_text("this is not json");
  expect_error("malformed");
  c.send_binary(std::string("\x00\x01\x02", 3));
  expect_error("binary");
  c.send_text(std::string(1 << 20, 'x'));
  expect_error("too_large");
  c.send_text(std::string(30000, '[') + std::string(30000, ']'));
  expect_error("malformed");
  c.send_text(R"({"type":"command","id":9,"name":"fly"})");
  expect_error("unknown_command");
  c.send_text(R"({"type":"command","id":10,"name":"play","args":{"from":"first"}})");
  expect_error("invalid");
  const auto ok = c.command(12, "gripper", {{"opening", 0.03}});
  ASSERT_TRUE(ok);
  EXPECT_EQ((*ok)["type"], "ack") << ok->dump();
  EXPECT_TRUE(c.read_type("state"));  // telemetry goes on
}

TEST(StationServer, ClosesWithAReasonAfterRepeatedGarbage) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  for (int i = 0; i < 80; ++i)
    c.send_text("garbage");
  const auto deadline = Clock::now() + 30s;
  while (!c.closed() && Clock::now() < deadline)
    (void)c.read_text(200ms);
  ASSERT_TRUE(c.closed());
  EXPECT_EQ(c.close_reason().code, websocket::close_code::policy_error);
  EXPECT_EQ(std::string(c.close_reason().reason.c_str()), "too many malformed messages");
  EXPECT_EQ(http_request(live.port(), http::verb::get, "/api/status").status, 200);
}

// Random commands as fast as one client can send them, for at least 3 s: every one answered
// exactly once, the loop and the telemetry going on meanwhile. (The loop's overruns and the
// state rate are figures: a loaded machine's scheduler decides them, not the server.)
TEST(StationServer, SurvivesThousandsOfRandomCommandsAnsweringEachWhileTheLoopGoesOn) {
  LiveStation live;
  WsClient c(live.port());
  ASSERT_EQ(c.connect(live.operator_path()), 101);
  ASSERT_TRUE(c.read_type("hello"));
  std::mt19937 rng(20240613);
  const std::vector<std::string> names = {"set_mode",    "set_param", "gripper", "sim_hand",
                                          "reset_fault", "jog",       "play",    "heartbeat",
                                          "nope",        ""};
  const std::vector<json> values = {1,
                                    -3.5,
                                    1e308,
                                    "hold",
                                    "guide",
                                    true,
                                    nullptr,
                                    json::array(),
                                    json::array({1, 2, 3}),
                                    json::object(),
                                    "torque_limit",
                                    0.02};
  const std::vector<std::string> keys = {"mode",  "name",   "value",   "opening",   "action",
                                         "force", "torque", "release", "spring_to", "x"};
  auto pick = [&](const auto& v) { return v[rng() % v.size()]; };
  const LoopProbe loop(live);
  const auto t0 = Clock::now();
  int acks = 0;
  int errors = 0;
  int states = 0;
  std::uint64_t sent = 0;
  std::map<std::uint64_t, json> replies;  // of the batch being read
  // Reads until every command sent so far is answered (the server bounds its reply queue, so
  // the client reads in batches); fails only if the connection is lost or stays silent.
  const auto read_replies = [&](std::uint64_t expected) {
    while (replies.size() < expected) {
      const auto m = c.read_json(30s);
      ASSERT_TRUE(m) << "nothing for 30 s with " << expected - replies.size()
                     << " replies missing, last command " << sent;
      states += (*m)["type"] == "state" ? 1 : 0;
      if ((*m)["type"] != "ack" && (*m)["type"] != "error") continue;
      ASSERT_EQ(message_violation(*m), "") << m->dump();
      ASSERT_TRUE(replies.emplace((*m)["id"].get<std::uint64_t>(), *m).second)
          << "answered twice: " << m->dump();
    }
    for (const auto& [r, reply] : replies)
      (reply["type"] == "ack" ? acks : errors) += 1;
    replies.clear();
  };
  std::uint64_t batch_start = 1;
  for (std::uint64_t id = 1; id <= 3000 || Clock::now() - t0 < 3s; ++id) {
    sent = id;
    json args = json::object();
    const int n = static_cast<int>(rng() % 3);
    for (int k = 0; k < n; ++k)
      args[pick(keys)] = pick(values);
    std::string name = pick(names);
    if (id % 7 == 0) {  // a valid one now and then: the stream must keep working
      name = "gripper";
      args = {{"action", id % 2 == 0 ? "open" : "close"}};
    }
    c.send_text(json{{"type", "command"}, {"id", id}, {"name", name}, {"args", args}}.dump());
    if (id % 50 == 0) {
      read_replies(id - batch_start + 1);
      if (HasFatalFailure()) return;
      batch_start = id + 1;
    }
  }
  // The last batch, however short: every command is answered before anything is counted.
  read_replies(sent - batch_start + 1);
  if (HasFatalFailure()) return;
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "[ figures  ] %llu random commands in %.2f s: %d acks, %d errors; meanwhile %.1f states "
      "per second to this client, and the loop ran %llu cycles, overruns %.2f %% of them\n",
      static_cast<unsigned long long>(sent), seconds, acks, errors, states / seconds,
      static_cast<unsigned long long>(loop.cycles()), 100 * loop.overrun_share());
  // The loop never waits on the server (it only reads and writes lock-free rings): it went on,
  // and so did the telemetry, even to the busy client.
  EXPECT_GT(loop.cycles(), 0u);
  EXPECT_GT(states, 0);
  EXPECT_EQ(static_cast<std::uint64_t>(acks + errors), sent);
  EXPECT_GT(errors, static_cast<int>(sent / 3));
  EXPECT_GE(acks, static_cast<int>(sent / 7));
  EXPECT_EQ(http_request(live.port(), http::verb::get, "/api/status").status, 200);
}

TEST(StationServer, ServesStatusParamsAndMetricsOverRest) {
  LiveStation live;
  // The bus timing is the loop's: wait for the first state the loop published.
  auto status = http_request(live.port(), http::verb::get, "/api/status");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (status.status == 200 && status.json()["bus_timing"].empty() &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    status = http_request(live.port(), http::verb::get, "/api/status");
  }
  ASSERT_EQ(status.status, 200);
  const json s = status.json();
  for (const char* key : {"mode", "fault", "pose", "timing", "drives", "clients", "simulated"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  ASSERT_EQ(s["bus_timing"].size(), 3U);
  for (const json& b : s["bus_timing"]) {
    EXPECT_EQ(b["feedback_deadline_us"], 515.0) << b.dump();  // the default bus plan's
    EXPECT_EQ(b["worst_cycle_us"], 892.0) << b.dump();
    EXPECT_EQ(b["late_frames"], 0) << b.dump();
    EXPECT_TRUE(b.contains("last_feedback_us") && b.contains("max_feedback_us")) << b.dump();
  }
  EXPECT_EQ(status.headers.at("Content-Type"), "application/json");
  const auto metrics = http_request(live.port(), http::verb::get, "/metrics");
  EXPECT_EQ(metrics.status, 200);
  for (const char* name :
       {"krhr_loop_latency_p99_us", "krhr_loop_compute_mean_us", "krhr_loop_overruns_total",
        "krhr_bus_load_ratio{bus=\"0\"}", "krhr_telemetry_clients", "krhr_telemetry_dropped_total",
        "krhr_commands_total", "krhr_command_errors_total",
        "krhr_bus_feedback_deadline_us{bus=\"2\"} 515", "krhr_bus_worst_cycle_us{bus=\"0\"} 892",
        "krhr_bus_late_frames_total{bus=\"1\"} 0"}) {
    EXPECT_NE(metrics.body.find(name), std::string::npos) << name << " in\n" << metrics.body;
  }
  EXPECT_EQ(http_request(live.port(), http::verb::post, "/api/status").status, 405);
  EXPECT_EQ(http_request(live.port(), http::verb::get, "/api/nothing").status, 404);
}

TEST(StationServer, ChangesAParameterOverRestOnlyWithTheBearerTokenAndTheLease) {
  LiveStation live;
  const std::string body = R"({"value":0.5})";
  WsClient holder(live.port());  // holds the operator lease; REST presents its key
  ASSERT_EQ(holder.connect(live.operator_path()), 101);
  const auto hello = holder.read_type("hello");
  ASSERT_TRUE(hello);
  const std::map<std::string, std::string> bearer = {
      {"Authorization", std::string("Bearer ") + kTestToken},
      {"X-Krhr-Lease", (*hello)["lease"].get<std::string>()}};
  EXPECT_EQ(http_request(live.port(), http::verb::put, "/api/params/torque_limit", body).status,
            401);
  EXPECT_EQ(http_request(live.port(), http::verb::put, "/api/params/torque_limit", body,
                         {{"Authorization", "Bearer wrong"}})
                .status,
            403);
  EXPECT_EQ(http_request(live.port(), http::verb::put, "/api/params/nope", body, bearer).status,
            404);
  const auto bad = http_request(live.port(), http::verb::put, "/api/params/torque_limit",
                                R"({"value":7})", bearer);
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["field"], "value");
  EXPECT_EQ(bad.json()["message"], "torque_limit must be in [0, 1.03] N m");
  EXPECT_EQ(http_request(live.port(), http::verb::put, "/api/params/torque_limit",
                         R"({"value":"x"})", bearer)
                .json()["field"],
            "value");
  const auto ok =
      http_request(live.port(), http::verb::put, "/api/params/torque_limit", body, bearer);
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_DOUBLE_EQ(ok.json()["value"].get<double>(), 0.5);
  for (const auto& p : http_request(live.port(), http::verb::get, "/api/params").json()) {
    if (p["name"] == "torque_limit") {
      EXPECT_DOUBLE_EQ(p["value"].get<double>(), 0.5);
    }
  }
}

TEST(StationServer, ServesStaticFilesWithTypesCachingAndNoEscape) {
  namespace fs = std::filesystem;
  const fs::path base = fs::temp_directory_path() / ("krhr_web_" + std::to_string(::getpid()));
  fs::create_directories(base / "web");
  std::ofstream(base / "web" / "index.html") << "<!doctype html><title>t</title>";
  std::ofstream(base / "web" / "app.mjs") << "export const x = 1;";
  std::ofstream(base / "web" / "m.wasm") << "\0asm";
  std::ofstream(base / "web" / "i.svg") << "<svg/>";
  std::ofstream(base / "secret") << "s";
  {
    server::ServerConfig config;
    config.web_root = base / "web";
    LiveStation live(config);
    const auto index = http_request(live.port(), http::verb::get, "/");
    EXPECT_EQ(index.status, 200);
    EXPECT_EQ(index.headers.at("Content-Type"), "text/html; charset=utf-8");
    EXPECT_EQ(index.headers.at("Cache-Control"), "no-cache");
    EXPECT_EQ(index.body, "<!doctype html><title>t</title>");
    const auto mjs = http_request(live.port(), http::verb::get, "/app.mjs");
    EXPECT_EQ(mjs.headers.at("Content-Type"), "text/javascript; charset=utf-8");
    EXPECT_EQ(mjs.headers.at("Cache-Control"), "public, max-age=300");
    EXPECT_EQ(mjs.headers.at("X-Content-Type-Options"), "nosniff");
    EXPECT_EQ(mjs.body, "export const x = 1;");
    EXPECT_EQ(http_request(live.port(), http::verb::get, "/m.wasm").headers.at("Content-Type"),
              "application/wasm");
    const auto svg = http_request(live.port(), http::verb::head, "/i.svg");
    EXPECT_EQ(svg.status, 200);
    EXPECT_EQ(svg.headers.at("Content-Type"), "image/svg+xml");
    EXPECT_EQ(http_request(live.port(), http::verb::get, "/../secret").status, 404);
    EXPECT_EQ(http_request(live.port(), http::verb::get, "/%2e%2e/secret").status, 404);
    const auto missing = http_request(live.port(), http::verb::get, "/missing.js");
    EXPECT_EQ(missing.status, 404);
    EXPECT_EQ(missing.body, "Not Found\n");
    EXPECT_EQ(missing.headers.at("Content-Type"), "text/plain; charset=utf-8");
    const auto post = http_request(live.port(), http::verb::post, "/index.html", "x");
    EXPECT_EQ(post.status, 405);
    EXPECT_EQ(post.headers.at("Allow"), "GET, HEAD");
    EXPECT_EQ(post.body, "Method Not Allowed\n");
    EXPECT_EQ(post.headers.at("Content-Type"), "text/plain; charset=utf-8");
  }
  fs::remove_all(base);
}

}  // namespace
}  // namespace krhr::test
