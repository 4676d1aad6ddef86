// `krhr [serve]` as a child process: option errors, --help, --port 0, the Host and Origin
// allow-lists given on the command line, and a clean exit on SIGTERM.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <regex>
#include <thread>

#include "tests/app/cli_test_support.hpp"
#include "tests/app/krhr_child.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::app {
namespace {

using Clock = std::chrono::steady_clock;
using test::config_arg;
using test::run_krhr;

// The binary as a child process, its output in files of the test's scratch folder.
class Station : public test::KrhrChild {
 public:
  explicit Station(std::vector<std::string> args)
      : KrhrChild(std::move(args), test::scratch_dir(), "station") {}
};

int status_with_host(unsigned short port, const std::string& host) {
  return krhr::test::http_request(port, krhr::test::http::verb::get, "/api/status", "",
                                  {{"Host", host}})
      .status;
}

TEST(StationCommand, HelpListsTheServerOptions) {
  const auto r = run_krhr("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--config", "--sim", "--can", "--can-trace", "--duration", "--bind",
                             "--port", "--token", "--web", "--telemetry-hz", "--db", "--log-hz",
                             "--allow-host NAME", "--allow-origin ORIGIN", "(repeatable"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
  EXPECT_EQ(run_krhr("serve --help").exit_code, 0);
}

TEST(StationCommand, AnUnknownOrMalformedOptionPrintsTheUsageAndExitsWithTwo) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : {
           Case{"--bogus", "unknown option '--bogus'"},
           Case{"serve --bogus", "unknown option '--bogus'"},
           Case{"--port 70000", "--port 70000 is outside"},
           Case{"--port", "--port needs a value"},
           Case{"--telemetry-hz 900", "--telemetry-hz 900 is outside"},
           Case{"--allow-host robot.lab:8080", "give the name without the port"},
           Case{"--allow-host http://robot.lab", "give only a host name"},
           Case{"--allow-host ''", "needs a host name"},
           Case{"--allow-origin robot.lab", "give scheme://host[:port]"},
           Case{"--allow-origin ftp://robot.lab", "the scheme must be http or https"},
           Case{"--allow-origin http://robot.lab/app", "an origin has no path"},
           Case{"--allow-origin", "--allow-origin needs a value"},
           Case{"--can 'can0,tcp://gw:1?local=2,can2'", "--can entry 'tcp://gw:1?local=2'"},
           Case{"--can udp://gw:20000", "the local port is missing (?local=LPORT)"},
           Case{"--can can0,,can2", "--can has an empty entry"},
       }) {
    const auto r = run_krhr(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("usage: krhr [serve] [options]"), std::string::npos) << c.args;
  }
  // The refusal of a --can entry names the forms that are allowed.
  const auto r = run_krhr("--can 'udp://gw:1?remote=3'");
  EXPECT_NE(r.err.find("allowed: a SocketCAN interface name (can0) or udp://HOST:PORT?local=LPORT"),
            std::string::npos)
      << r.err;
}

TEST(DrivesCommands, RefuseBadOptionsWithTheirUsage) {
  auto r = run_krhr("drives");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("say scan or check"), std::string::npos) << r.err;
  r = run_krhr("drives scan");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--can is required"), std::string::npos) << r.err;
  r = run_krhr("drives check --can can0,can1 --cycles 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--cycles needs a whole number 1..10000000"), std::string::npos) << r.err;
  r = run_krhr("drives scan --can can0,can1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--can names 2 buses but the drive plan has 3"), std::string::npos) << r.err;
  r = run_krhr("sim-drives --can vcan0 --rt-priority 100");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--rt-priority needs a whole number 0..99"), std::string::npos) << r.err;
  r = run_krhr("sim-drives --can vcan0 --duration -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("usage: krhr sim-drives"), std::string::npos) << r.err;
  EXPECT_EQ(run_krhr("sim-drives --help").exit_code, 0);
  EXPECT_EQ(run_krhr("drives --help").exit_code, 0);
}

TEST(StationCommand, RefusesANonLoopbackBindWithoutAToken) {
  ::unsetenv("KRHR_TOKEN");
  const auto r = run_krhr("--bind 0.0.0.0 --port 0 --duration 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is not a loopback address: give an operator token"), std::string::npos)
      << r.err;
}

// One run: --port 0 prints the port it got; Host and Origin follow the allow-lists given on
// the command line; SIGTERM stops it cleanly with exit code 0.
TEST(StationCommand, ServesTheAllowedHostsAndOriginsOnAFreePortAndStopsOnSigterm) {
  const auto db = test::scratch_dir() / "station_command.db";
  Station station({"--port", "0", "--db", db.string(), "--print-hz", "0", "--token", "cli-token",
                   "--allow-host", "robot.lab", "--allow-host", "Station.Example", "--allow-origin",
                   "http://dash.lab:9000", "--allow-origin", "https://ui.lab/", "--config",
                   std::string(KRHR_SOURCE_DIR) + "/config/robot.json"});
  const auto port = station.port(std::chrono::seconds(30));
  ASSERT_TRUE(port) << station.out() << station.err();
  ASSERT_NE(*port, 0);
  const std::string p = ":" + std::to_string(*port);

  // Host: the bind address and loopback names, the allowed names (any case, with or without
  // our port); anything else, or another port, is 421.
  EXPECT_EQ(status_with_host(*port, "127.0.0.1" + p), 200);
  EXPECT_EQ(status_with_host(*port, "localhost" + p), 200);
  EXPECT_EQ(status_with_host(*port, "robot.lab" + p), 200);
  EXPECT_EQ(status_with_host(*port, "robot.lab"), 200);
  EXPECT_EQ(status_with_host(*port, "station.example" + p), 200);
  EXPECT_EQ(status_with_host(*port, "evil.example" + p), 421);
  EXPECT_EQ(status_with_host(*port, "robot.lab.evil.example" + p), 421);
  EXPECT_EQ(status_with_host(*port, "robot.lab:1"), 421);
  const auto refused = krhr::test::http_request(*port, krhr::test::http::verb::get, "/", "",
                                                {{"Host", "evil.example" + p}});
  EXPECT_NE(refused.body.find("Misdirected Request"), std::string::npos) << refused.body;

  // Origin of the WebSocket upgrade: the page's own origin, or an allowed one; others 403.
  auto upgrade = [&](const std::string& host, const std::string& origin) {
    return krhr::test::WsClient(*port).connect("/ws", host, origin);
  };
  EXPECT_EQ(upgrade("robot.lab" + p, "http://robot.lab" + p), 101);  // same origin
  EXPECT_EQ(upgrade("127.0.0.1" + p, "http://dash.lab:9000"), 101);
  EXPECT_EQ(upgrade("127.0.0.1" + p, "HTTP://DASH.LAB:9000"), 101);
  EXPECT_EQ(upgrade("127.0.0.1" + p, "https://ui.lab"), 101);   // given with a trailing slash
  EXPECT_EQ(upgrade("127.0.0.1" + p, "http://dash.lab"), 403);  // another port: another origin
  EXPECT_EQ(upgrade("127.0.0.1" + p, "http://ui.lab"), 403);    // another scheme
  EXPECT_EQ(upgrade("127.0.0.1" + p, "http://evil.example"), 403);
  EXPECT_EQ(upgrade("evil.example" + p, "http://dash.lab:9000"), 421);  // Host first

  station.signal(SIGTERM);
  const auto code = station.wait(std::chrono::seconds(20));
  ASSERT_TRUE(code) << "still running 20 s after SIGTERM";
  EXPECT_EQ(*code, 0) << station.err();
  EXPECT_NE(station.out().find("krhr: stopped after"), std::string::npos) << station.out();
}

}  // namespace
}  // namespace krhr::app
