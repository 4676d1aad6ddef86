// Connection caps and running out of file descriptors, against the live server: more
// connections than the caps allow (from one address and from several), and an accept loop that
// hits EMFILE, while the operator's commands keep going through.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <thread>
#include <vector>

#include "server/api/peer_key.hpp"
#include "server/net/connection_limits.hpp"
#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/support/eventually.hpp"

namespace krhr::test {
namespace {

TEST(PeerKey, IsTheIpv4AddressOrTheIpv6Slash64) {
  EXPECT_EQ(server::peer_key(net::ip::make_address("192.0.2.7")), "192.0.2.7");
  EXPECT_EQ(server::peer_key(net::ip::make_address("::ffff:192.0.2.7")), "192.0.2.7");
  EXPECT_EQ(server::peer_key(net::ip::make_address("2001:db8:1:2:aaaa::1")), "2001:db8:1:2::/64");
  EXPECT_EQ(server::peer_key(net::ip::make_address("2001:db8:1:2:bbbb::9")), "2001:db8:1:2::/64");
}

TEST(ConnectionLimiter, CapsPerAddressAndInTotalAndReleasesWithTheSlot) {
  server::ConnectionLimiter limiter({5, 2});
  const auto a = net::ip::make_address("192.0.2.1");
  const auto b6 = net::ip::make_address("2001:db8::1");
  const auto b6_other = net::ip::make_address("2001:db8::2");  // the same /64
  std::vector<server::ConnectionLimiter::Slot> held;
  for (int i = 0; i < 2; ++i)
    held.push_back(std::move(*limiter.admit(a).slot));
  const auto third = limiter.admit(a);
  EXPECT_FALSE(third.slot);
  EXPECT_EQ(third.refusal, server::ConnectionLimiter::Refusal::kPerAddress);
  held.push_back(std::move(*limiter.admit(b6).slot));
  held.push_back(std::move(*limiter.admit(b6_other).slot));
  EXPECT_FALSE(limiter.admit(b6).slot);
  held.push_back(std::move(*limiter.admit(net::ip::make_address("192.0.2.2")).slot));
  const auto full = limiter.admit(net::ip::make_address("192.0.2.3"));
  EXPECT_FALSE(full.slot);
  EXPECT_EQ(full.refusal, server::ConnectionLimiter::Refusal::kTotal);
  EXPECT_EQ(limiter.counters().open, 5U);
  held.erase(held.begin());  // one of a's goes
  EXPECT_EQ(limiter.counters().open, 4U);
  EXPECT_TRUE(limiter.admit(a).slot);  // admitted and released at once
  const auto c = limiter.counters();
  EXPECT_EQ(c.open, 4U);
  EXPECT_EQ(c.accepted, 6U);
  EXPECT_EQ(c.refused_per_address, 2U);
  EXPECT_EQ(c.refused_total, 1U);
}

TEST(DescriptorBudget, FitsTheCapsBelowTheDescriptorLimit) {
  const auto b = server::fit_descriptor_budget({1000000, 32});
  ASSERT_GT(b.limit, server::kDescriptorsBesideConnections);
  EXPECT_TRUE(b.lowered);
  EXPECT_EQ(b.caps.total, (b.limit - server::kDescriptorsBesideConnections) / 2);
  rlimit now{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &now), 0);
  EXPECT_EQ(now.rlim_cur, now.rlim_max);  // raised to the hard limit
  const auto small = server::fit_descriptor_budget({16, 32});
  EXPECT_FALSE(small.lowered);
  EXPECT_EQ(small.caps.total, 16U);
  EXPECT_EQ(small.caps.per_address, 16U);
}

// A raw TCP connection from `source` (any of 127.0.0.0/8), idle: it sends nothing.
class RawConnection {
 public:
  RawConnection() : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {}
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(RawConnection&& o) noexcept : fd_(std::exchange(o.fd_, -1)), got_(o.got_) {}
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connect(unsigned short port, const char* source = "127.0.0.1") {
    sockaddr_in local{};
    local.sin_family = AF_INET;
    ::inet_pton(AF_INET, source, &local.sin_addr);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) return false;
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    return ::connect(fd_, reinterpret_cast<sockaddr*>(&to), sizeof to) == 0;
  }
  // Reads what arrived within `timeout`; true once the server closed the connection.
  bool closed_by_server(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char buf[512];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      got_.append(buf, static_cast<std::size_t>(n));
      return closed_by_server(timeout);
    }
    return n == 0 || (n < 0 && errno != EAGAIN);
  }
  [[nodiscard]] const std::string& received() const { return got_; }

 private:
  int fd_;
  std::string got_;
};

void expect_commands_answered(WsClient& op, std::uint64_t& id, const char* when) {
  for (int i = 0; i < 3; ++i) {
    const auto reply = op.command(id++, "gripper", {{"action", i % 2 == 0 ? "open" : "close"}});
    ASSERT_TRUE(reply) << when;
    EXPECT_EQ((*reply)["type"], "ack") << when << ": " << reply->dump();
  }
}

TEST(ConnectionCaps, RefuseConnectionsBeyondTheCapsWith503WhileTheOperatorKeepsCommanding) {
  server::ServerConfig config;
  config.connection_caps = {24, 8};
  LiveStation live(std::move(config));
  WsClient op(live.port());
  ASSERT_EQ(op.connect(live.operator_path()), 101);
  ASSERT_EQ(op.read_type("hello").value()["role"], "operator");
  std::uint64_t id = 1;

  // One address: the operator holds 1 of its 8; 20 more connections: 7 held, 13 refused.
  std::vector<RawConnection> flood(20);
  for (auto& c : flood)
    ASSERT_TRUE(c.connect(live.port()));
  ASSERT_TRUE(
      eventually([&] { return live.server->counters().connections_refused_address_cap == 13; }));
  int refused = 0;
  for (auto& c : flood) {
    if (!c.closed_by_server(std::chrono::milliseconds(500))) continue;
    ++refused;
    EXPECT_NE(c.received().find("HTTP/1.1 503 Service Unavailable"), std::string::npos);
    EXPECT_NE(c.received().find("this address holds as many connections as one address may"),
              std::string::npos)
        << c.received();
  }
  EXPECT_EQ(refused, 13);
  expect_commands_answered(op, id, "with the address at its cap");

  // Another address still gets in.
  WsClient viewer(live.port());
  viewer.source_address = "127.0.0.2";
  ASSERT_EQ(viewer.connect("/ws"), 101);
  EXPECT_EQ(viewer.read_type("hello").value()["role"], "viewer");

  // Fill the total (8 + 1 + 15 = 24) from two more addresses, then one more is refused.
  std::vector<RawConnection> more(15);
  for (std::size_t i = 0; i < more.size(); ++i)
    ASSERT_TRUE(more[i].connect(live.port(), i < 8 ? "127.0.0.3" : "127.0.0.4"));
  ASSERT_TRUE(eventually([&] { return live.server->counters().connections_open == 24; }));
  RawConnection beyond;
  ASSERT_TRUE(beyond.connect(live.port(), "127.0.0.5"));
  EXPECT_TRUE(beyond.closed_by_server(std::chrono::seconds(30)));
  EXPECT_NE(beyond.received().find("as many connections as it serves"), std::string::npos)
      << beyond.received();
  expect_commands_answered(op, id, "with the station at its total cap");
  const auto c = live.server->counters();
  EXPECT_EQ(c.connections_refused_address_cap, 13U);
  EXPECT_EQ(c.connections_refused_total_cap, 1U);

  // The flood goes: the first address is served again.
  flood.clear();
  more.clear();
  ASSERT_TRUE(eventually([&] { return live.server->counters().connections_open == 2; }));
  WsClient again(live.port());
  ASSERT_EQ(again.connect("/ws"), 101);
  EXPECT_EQ(again.read_type("hello").value()["role"], "viewer");
}

// The descriptors open in this process.
std::set<int> open_descriptors() {
  std::set<int> fds;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd"))
    fds.insert(std::stoi(e.path().filename().string()));
  return fds;
}

TEST(ConnectionCaps, OutOfDescriptorsTheServerAnswers503AndDrainsTheBacklogWithoutSpinning) {
  server::ServerConfig config;
  config.connection_caps = {100000, 100000};  // only the descriptors limit the server
  LiveStation live(std::move(config));
  WsClient op(live.port());
  ASSERT_EQ(op.connect(live.operator_path()), 101);
  ASSERT_EQ(op.read_type("hello").value()["role"], "operator");
  std::uint64_t id = 1;

  // The clients' sockets exist before the limit is lowered; connecting needs no descriptor.
  constexpr int kClients = 60;
  std::vector<RawConnection> clients(kClients);
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_NOFILE, &saved), 0);
  // Leave the server 4 free descriptor numbers below the limit.
  const std::set<int> open = open_descriptors();
  int limit = 0;
  for (int free = 0; free < 4; ++limit) {
    if (!open.contains(limit)) ++free;
  }
  rlimit low = saved;
  low.rlim_cur = static_cast<rlim_t>(limit);
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &low), 0);
  for (auto& c : clients)
    EXPECT_TRUE(c.connect(live.port()));
  // Every connection is either held or answered (the operator's WebSocket is one more).
  ASSERT_TRUE(eventually([&] {
    const auto c = live.server->counters();
    return c.connections_open + c.connections_refused_no_descriptor >= kClients + 1;
  }));
  int answered_503 = 0;
  for (auto& c : clients) {
    if (c.closed_by_server(std::chrono::milliseconds(500)) &&
        c.received().find("503 Service Unavailable") != std::string::npos) {
      ++answered_503;
    }
  }
  expect_commands_answered(op, id, "out of descriptors");
  const auto c = live.server->counters();
  ASSERT_EQ(setrlimit(RLIMIT_NOFILE, &saved), 0);
  std::printf(
      "[ figures ] %d of %d connections answered 503 out of descriptors; accept errors %llu,"
      " drained with the reserve %llu\n",
      answered_503, kClients, static_cast<unsigned long long>(c.accept_errors),
      static_cast<unsigned long long>(c.connections_refused_no_descriptor));
  EXPECT_GE(answered_503, 50);
  EXPECT_GE(c.connections_refused_no_descriptor, static_cast<std::uint64_t>(answered_503));
  // Each failed accept drained a connection, or found none waiting and waited for the next:
  // no spinning on the same error (Linux fails accept() with EMFILE even with none waiting).
  EXPECT_GE(c.accept_errors, 1U);
  EXPECT_LE(c.accept_errors, 2 * c.connections_refused_no_descriptor + 2);

  clients.clear();
  ASSERT_TRUE(eventually([&] {
    WsClient late(live.port());
    return late.connect("/ws") == 101 && late.read_type("hello");
  }));
  expect_commands_answered(op, id, "after the descriptors came back");
}

}  // namespace
}  // namespace krhr::test
