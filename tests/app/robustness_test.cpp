// The running binary under abuse from loopback (issue 16): malformed and oversized HTTP, slow
// clients holding connections open, invalid UTF-8 and binary WebSocket frames, deep JSON and
// thousands of bad commands. Afterwards the control loop still runs (its cycles advance, no
// fault), the robot has not moved, the next good client is served, and the memory stayed within
// a generous bound. The figures are printed; no rate or latency is asserted (the machine is
// shared). Connection caps may answer 429 or 503 while the abuse lasts: both count as refused.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/app/cli_test_support.hpp"
#include "tests/app/krhr_child.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::app {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;
using namespace std::chrono_literals;
namespace http = krhr::test::http;

constexpr const char* kToken = "52f0c1d9a4e3b8760f1e2d3c4b5a6978";  // 128 bits, as --token requires

// A TCP connection that sends whatever bytes it is given.
class RawConnection {
 public:
  explicit RawConnection(unsigned short port) : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = fd_ >= 0 &&
                 ::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  [[nodiscard]] bool connected() const { return connected_; }

  // Sends all of `data`; false once the server closed or reset the connection.
  bool send(std::string_view data) {
    while (!data.empty()) {
      const ssize_t n = ::send(fd_, data.data(), data.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      data.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }

  // The status code of the first response line received within `timeout`; 0 when the server
  // closed the connection without answering, -1 when nothing came in time.
  int read_status(std::chrono::milliseconds timeout) {
    std::string got;
    const auto deadline = Clock::now() + timeout;
    while (got.find("\r\n") == std::string::npos) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) return -1;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char buffer[512];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      got.append(buffer, static_cast<std::size_t>(n));
    }
    if (got.rfind("HTTP/1.", 0) != 0 || got.size() < 12) return 0;
    return std::atoi(got.c_str() + 9);
  }

 private:
  int fd_;
  bool connected_ = false;
};

// Answers per status code ("0" = closed without answer, "-1" = no answer in time).
using Tally = std::map<int, int>;
std::string shown(const Tally& tally) {
  std::string out;
  for (const auto& [status, count] : tally)
    out += (out.empty() ? "" : ", ") + std::to_string(count) + " x " + std::to_string(status);
  return out;
}

long rss_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

std::optional<double> metric(const std::string& text, const std::string& name) {
  const auto at = text.find("\n" + name + " ");
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(text.c_str() + at + name.size() + 2, nullptr);
}

// GET with retries: the answer once the server gives one other than 429/503 (or the last).
krhr::test::HttpResult get(unsigned short port, const std::string& target,
                           std::chrono::seconds patience = 30s) {
  const auto deadline = Clock::now() + patience;
  krhr::test::HttpResult last;
  while (true) {
    try {
      last = krhr::test::http_request(port, http::verb::get, target);
      if (last.status != 429 && last.status != 503) return last;
    } catch (const std::exception&) {
      last = {};
    }
    if (Clock::now() > deadline) return last;
    std::this_thread::sleep_for(200ms);
  }
}

struct Figures {
  double cycles = 0;
  double overruns = 0;
  double fault_code = -1;
  double loop_rate_hz = 0;
  Clock::time_point at;
};

Figures loop_figures(unsigned short port) {
  const auto m = get(port, "/metrics");
  Figures f;
  f.at = Clock::now();
  f.cycles = metric(m.body, "krhr_loop_cycles_total").value_or(-1);
  f.overruns = metric(m.body, "krhr_loop_overruns_total").value_or(-1);
  f.fault_code = metric(m.body, "krhr_fault_code").value_or(-1);
  f.loop_rate_hz = metric(m.body, "krhr_loop_rate_hz").value_or(-1);
  return f;
}

// The latest state a fresh viewer receives.
std::optional<json> state_of(unsigned short port) {
  krhr::test::WsClient viewer(port);
  if (viewer.connect("/ws") != 101) return std::nullopt;
  return viewer.read_type("state", 10s);
}

double distance_m(const json& a, const json& b) {
  double d2 = 0;
  for (std::size_t i = 0; i < 3; ++i)
    d2 += std::pow(a["pose"]["p"][i].get<double>() - b["pose"]["p"][i].get<double>(), 2);
  return std::sqrt(d2);
}

double angle_rad(const json& a, const json& b) {
  double dot = 0;
  for (std::size_t i = 0; i < 4; ++i)
    dot += a["pose"]["quat_wxyz"][i].get<double>() * b["pose"]["quat_wxyz"][i].get<double>();
  return 2 * std::acos(std::min(1.0, std::abs(dot)));
}

// ---- the abuse ----

constexpr char kNulInTarget[] = "GET /\0api HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";

Tally malformed_requests(unsigned short port, int rounds) {
  const std::vector<std::string> requests = {
      "GARBAGE\r\n\r\n",
      "GET\r\n\r\n",
      "GET /api/status HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n",
      "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: -1\r\n\r\n",
      "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: abc\r\n\r\n",
      "PUT /api/params/torque_limit HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 5\r\n"
      "Content-Length: 7\r\n\r\n{\"v\":1}",
      "POST /api/programs HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\n"
      "zz\r\n{}\r\n0\r\n\r\n",
      std::string(kNulInTarget, sizeof kNulInTarget - 1),
      "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n",
      "GET /api/sessions?from=%zz&to=%%%% HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
      "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03",  // a TLS ClientHello on the plain port
  };
  Tally tally;
  for (int r = 0; r < rounds; ++r) {
    for (const auto& request : requests) {
      RawConnection c(port);
      if (!c.connected() || !c.send(request)) {
        ++tally[0];
        continue;
      }
      ++tally[c.read_status(10s)];
    }
  }
  return tally;
}

Tally oversized_requests(unsigned short port) {
  Tally tally;
  {  // 1 MiB of headers
    RawConnection c(port);
    std::string head = "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    for (int i = 0; i < 16384; ++i)
      head += "X-Filler-" + std::to_string(i) + ": " + std::string(48, 'x') + "\r\n";
    (void)c.send(head + "\r\n");
    ++tally[c.read_status(10s)];
  }
  {  // one header line of 1 MiB
    RawConnection c(port);
    (void)c.send("GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Long: " +
                 std::string(1 << 20, 'y') + "\r\n\r\n");
    ++tally[c.read_status(10s)];
  }
  {  // a body announced at 100 MiB, 4 MiB of it sent
    RawConnection c(port);
    (void)c.send("POST /api/programs HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " +
                 std::string(kToken) + "\r\nContent-Length: 104857600\r\n\r\n");
    const std::string chunk(64 * 1024, '[');
    for (int i = 0; i < 64 && c.send(chunk); ++i) {
    }
    ++tally[c.read_status(10s)];
  }
  {  // a chunked body without end
    RawConnection c(port);
    (void)c.send(
        "PUT /api/programs/1 HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n\r\n");
    const std::string piece = "10000\r\n" + std::string(0x10000, 'z') + "\r\n";
    for (int i = 0; i < 64 && c.send(piece); ++i) {
    }
    ++tally[c.read_status(10s)];
  }
  return tally;
}

struct SlowFigures {
  int held = 0;    // slow connections open while the good client asked
  Tally good;      // the good client's answers meanwhile
  Tally slow_end;  // what the slow clients got in the end
};

// Connections that send a request one header byte every 250 ms, for `seconds`.
SlowFigures slow_clients(unsigned short port, int count, int seconds) {
  SlowFigures f;
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < count; ++i) {
    auto c = std::make_unique<RawConnection>(port);
    if (c->connected() && c->send("GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: "))
      slow.push_back(std::move(c));
  }
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < end) {
    int open = 0;
    for (auto& c : slow)
      open += c->send("s") ? 1 : 0;
    f.held = std::max(f.held, open);
    try {
      ++f.good[krhr::test::http_request(port, http::verb::get, "/api/status").status];
    } catch (const std::exception&) {
      ++f.good[0];
    }
    std::this_thread::sleep_for(250ms);
  }
  for (auto& c : slow) {
    (void)c->send("\r\n\r\n");
    ++f.slow_end[c->read_status(10s)];
  }
  return f;
}

struct WsFigures {
  int connections = 0;
  int closed_by_server = 0;  // connections the server ended (abuse limit, invalid UTF-8)
  int errors = 0;            // error replies
  int acks = 0;              // acks to the bad commands: must stay 0
  int unanswered = 0;        // bad commands without a reply before their connection ended
};

void count_reply(WsFigures& f, const std::optional<json>& reply) {
  if (!reply) {
    ++f.unanswered;
  } else if ((*reply)["type"] == "ack") {
    ++f.acks;
  } else {
    ++f.errors;
  }
}

// Frames the server must refuse: invalid UTF-8, binary, too deep, too large, not JSON.
WsFigures bad_frames(unsigned short port) {
  WsFigures f;
  const std::vector<std::pair<bool, std::string>> frames = {
      {true, "\xff\xfe\xfd"},
      {true, "{\"type\":\"command\",\"id\":1,\"name\":\"\xc3\x28\"}"},
      {false, std::string("\x00\x01\x02\x03", 4)},
      {false, "{\"type\":\"command\",\"id\":1,\"name\":\"estop\"}"},
      {true, std::string(60000, '[')},
      {true, std::string(100000, '[')},
      {true, "{\"type\":\"command\",\"id\":1,\"name\":\"jog\",\"args\":{\"linear\":" +
                 std::string(5000, '[') + std::string(5000, ']') + "}}"},
      {true, "{\"type\":\"command\",\"id\":1,"},
      {true, ""},
  };
  for (int round = 0; round < 10; ++round) {
    for (const auto& [text, frame] : frames) {
      krhr::test::WsClient c(port);
      if (c.connect("/ws") != 101) continue;
      ++f.connections;
      for (int i = 0; i < 5; ++i) {
        if (text) {
          c.send_text(frame);
        } else {
          c.send_binary(frame);
        }
      }
      // Replies (errors) until the server closes or goes quiet.
      for (int i = 0; i < 5; ++i) {
        const auto m = c.read_type("error", 2s);
        if (!m) break;
        ++f.errors;
      }
      if (c.closed()) ++f.closed_by_server;
    }
  }
  return f;
}

// Thousands of commands that parse as commands but are invalid, from the operator: none may be
// applied. Sent in batches, each answered before the next.
WsFigures bad_commands(unsigned short port, int count) {
  WsFigures f;
  const std::vector<std::pair<std::string, json>> bad = {
      {"fly", json::object()},
      {"set_mode", {{"mode", "warp"}}},
      {"set_param", {{"name", "torque_limit"}, {"value", 1e9}}},
      {"set_param", {{"name", "torque_limit"}, {"value", "high"}}},
      {"set_param", {{"name", "nope"}, {"value", 1}}},
      {"jog", {{"linear", {50.0, 0, 0}}}},
      {"jog", {{"linear", {0.01, 0}}}},
      {"jog", {{"angular", {0, 0, 1e6}}, {"frame", "moon"}}},
      {"gripper", {{"opening", -3.0}}},
      {"gripper", {{"action", "explode"}}},
      {"sim_hand", {{"force", {1e9, 0, 0}}, {"torque", {0, 0, 0}}}},
      {"sim_hand", {{"spring_to", {{"p", {0, 0}}}}}},
      {"record_waypoint", {{"dwell", -1.0}}},
      {"move_waypoint", {{"from", -1}, {"to", 2}}},
      {"set_speed", {{"scale", 7.0}}},
      {"play", {{"from", "start"}}},
      {"estop", {{"now", true}}},
  };
  auto op = std::make_unique<krhr::test::WsClient>(port);
  std::uint64_t id = 1000;
  auto connect_operator = [&] {
    op = std::make_unique<krhr::test::WsClient>(port);
    if (op->connect(std::string("/ws?token=") + kToken) != 101) return false;
    ++f.connections;
    const auto lease = op->command(id++, "take_control");
    return lease && (*lease)["type"] == "ack";
  };
  if (!connect_operator()) return f;
  constexpr int kBatch = 50;
  for (int sent = 0; sent < count;) {
    std::vector<std::uint64_t> ids;
    for (int i = 0; i < kBatch && sent < count; ++i, ++sent) {
      const auto& [name, args] = bad[static_cast<std::size_t>(sent) % bad.size()];
      ids.push_back(id);
      op->send_text(json{{"type", "command"}, {"id", id++}, {"name", name}, {"args", args}}.dump());
    }
    for (const std::uint64_t i : ids)
      count_reply(f, op->reply_to(i, 10s));
    if (op->closed()) {
      ++f.closed_by_server;
      if (!connect_operator()) break;
    }
  }
  return f;
}

TEST(Robustness, AbuseFromLoopbackStopsNeitherTheLoopNorMovesTheRobot) {
  const auto db = test::scratch_dir() / "robustness.db";
  test::KrhrChild station({"--port", "0", "--db", db.string(), "--print-hz", "0", "--token", kToken,
                           "--config", std::string(KRHR_SOURCE_DIR) + "/config/robot.json"},
                          test::scratch_dir(), "robustness");
  const auto port_found = station.port(30s);
  ASSERT_TRUE(port_found) << station.out() << station.err();
  const unsigned short port = *port_found;

  // At rest in hold, before.
  std::optional<json> before;
  const auto settle_deadline = Clock::now() + 60s;
  while (Clock::now() < settle_deadline) {
    before = state_of(port);
    if (before && (*before)["mode"] == "hold") break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_TRUE(before && (*before)["mode"] == "hold") << (before ? before->dump() : "no state");
  std::this_thread::sleep_for(1s);
  before = state_of(port);
  ASSERT_TRUE(before);
  const Figures f0 = loop_figures(port);
  const long rss0 = rss_kib(station.pid());
  ASSERT_GT(f0.cycles, 0);

  const auto t0 = Clock::now();
  const Tally malformed = malformed_requests(port, 20);
  const Tally oversized = oversized_requests(port);
  const SlowFigures slow = slow_clients(port, 64, 5);
  const WsFigures frames = bad_frames(port);
  const WsFigures commands = bad_commands(port, 3000);
  const double abuse_s = std::chrono::duration<double>(Clock::now() - t0).count();

  // The next good client is served: HTTP and a WebSocket viewer.
  const auto status = get(port, "/api/status");
  EXPECT_EQ(status.status, 200) << status.body;
  const auto after = state_of(port);
  ASSERT_TRUE(after) << "no state for a viewer after the abuse";
  const Figures f1 = loop_figures(port);
  std::this_thread::sleep_for(1s);
  const long rss1 = rss_kib(station.pid());
  EXPECT_TRUE(station.running()) << station.err();

  const double loop_hz =
      (f1.cycles - f0.cycles) / std::chrono::duration<double>(f1.at - f0.at).count();
  const double moved_m = distance_m(*before, *after);
  const double turned_rad = angle_rad(*before, *after);
  std::printf(
      "robustness: %.1f s of abuse\n"
      "  malformed requests: %s\n"
      "  oversized requests: %s\n"
      "  slow clients: %d held open 5 s; the good client meanwhile: %s; the slow ones at the end: "
      "%s\n"
      "  bad frames: %d connections, %d closed by the server, %d error replies\n"
      "  bad commands: 3000 on %d operator connections, %d errors, %d acks, %d unanswered\n"
      "  loop: %.0f cycles at %.0f Hz over the abuse (metric %.0f Hz), overruns %.0f -> %.0f, "
      "fault code %.0f, mode %s\n"
      "  pose: moved %.3f mm, turned %.5f rad\n"
      "  RSS: %ld -> %ld KiB (%+ld)\n",
      abuse_s, shown(malformed).c_str(), shown(oversized).c_str(), slow.held,
      shown(slow.good).c_str(), shown(slow.slow_end).c_str(), frames.connections,
      frames.closed_by_server, frames.errors, commands.connections, commands.errors, commands.acks,
      commands.unanswered, f1.cycles - f0.cycles, loop_hz, f1.loop_rate_hz, f0.overruns,
      f1.overruns, f1.fault_code, (*after)["mode"].dump().c_str(), moved_m * 1e3, turned_rad, rss0,
      rss1, rss1 - rss0);

  // Every malformed request was refused (4xx) or its connection closed, in time; none was
  // served, none made the server fail (5xx other than 503 from a connection cap).
  for (const Tally* t : {&malformed, &oversized}) {
    for (const auto& [code, n] : *t) {
      EXPECT_TRUE(code == 0 || (code >= 400 && code < 500) || code == 503 || code == 505)
          << n << " malformed requests answered " << code << " (-1: no answer within 10 s)";
    }
  }
  EXPECT_EQ(commands.acks, 0) << "bad commands were accepted";
  EXPECT_GT(commands.errors, 2500) << "bad commands went unanswered";
  // The loop kept running, without a fault.
  EXPECT_GT(f1.cycles, f0.cycles + 1000);
  EXPECT_EQ(f1.fault_code, 0);
  EXPECT_EQ((*after)["mode"], "hold") << after->dump();
  // The robot did not move (hold in simulation creeps by micrometres).
  EXPECT_LT(moved_m, 0.5e-3);
  EXPECT_LT(turned_rad, 0.005);
  // Memory: bounded (ASan's quarantine of freed blocks alone may hold 256 MiB).
  EXPECT_LT(rss1 - rss0, 320L * 1024) << "RSS grew from " << rss0 << " to " << rss1 << " KiB";
}

}  // namespace
}  // namespace krhr::app
