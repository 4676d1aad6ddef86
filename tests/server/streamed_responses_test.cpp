// The heavy streamed responses (CSV and MCAP exports, large samples answers) go through a wide
// socket send buffer while they stream, and the connection gets its own small one back after
// (telemetry flow control needs it small): observed on the server's end of a loopback
// connection, which is a descriptor of this process. And the MCAP export is one of the heavy
// reads that share the response budget. No timing involved: the client reads at its own pace.
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <filesystem>
#include <thread>

#include "server/api/session_routes.hpp"
#include "server/net/station_server.hpp"
#include "server/store/session_store.hpp"
#include "tests/server/ws_test_client.hpp"
#include "tests/station/station_fixture.hpp"
#include "tests/store/store_test_support.hpp"

namespace krhr::test {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
using tcp = net::ip::tcp;

constexpr const char* kToken = "streamed-responses-test-token-0123456789";
constexpr int kOwnSendBuffer = 8 * 1024;           // ServerConfig::send_buffer_bytes
constexpr std::size_t kStreamBuffer = 256 * 1024;  // SessionApiOptions::stream_send_buffer_bytes

// SO_SNDBUF of descriptor `fd` as the kernel reports it (twice what was set, on Linux).
int send_buffer(int fd) {
  int value = 0;
  socklen_t size = sizeof value;
  if (getsockopt(fd, SOL_SOCKET, SO_SNDBUF, &value, &size) != 0) return -1;
  return value;
}

// The server's end of the loopback connection whose client end is `client`: the descriptor of
// this process whose peer is the client's address; -1 while the server has not accepted it.
int server_end(tcp::socket& client) {
  const tcp::endpoint local = client.local_endpoint();
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    const int fd = std::stoi(entry.path().filename().string());
    if (fd == client.native_handle()) continue;
    sockaddr_in peer{};
    socklen_t size = sizeof peer;
    if (getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &size) != 0) continue;
    if (peer.sin_family == AF_INET && ntohs(peer.sin_port) == local.port()) return fd;
  }
  return -1;
}

class StreamedResponsesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = folder_.file("streams.db");
    {
      store::SessionStore store(db_);
      id_ = store.begin_session("1.0", "{}", 1000);
      // 6000 rows of every column: a CSV of about 6.5 MB, far more than any socket buffer.
      store::test::write_session_data(db_, id_, store::test::synthetic_samples(6000, 1000), {});
      store.end_session(id_, store::EndReason::kStopped);
    }
    station_ = std::make_unique<rt::Station>(default_sim_settings());
    server::ServerConfig config;
    config.port = 0;
    config.token = kToken;
    config.send_buffer_bytes = kOwnSendBuffer;
    config.log = [](std::string_view) {};
    server_ = std::make_unique<server::StationServer>(*station_, std::move(config));
    server::SessionApiOptions options;
    options.db_path = db_;
    options.operator_token = kToken;
    options.stream_send_buffer_bytes = kStreamBuffer;
    customize(options);
    api_ = std::make_unique<server::SessionApi>(std::move(options));
    api_->add_routes(server_->router_for_setup());
    server_->start();
  }
  void TearDown() override {
    server_->stop();
    api_.reset();
    server_.reset();
    station_.reset();
  }
  virtual void customize(server::SessionApiOptions&) {}

  // A keep-alive connection whose client end reads only when asked (a small receive buffer).
  tcp::socket connect() {
    tcp::socket socket(ioc_);
    socket.open(tcp::v4());
    socket.set_option(net::socket_base::receive_buffer_size(4096));
    socket.connect({net::ip::make_address("127.0.0.1"), server_->port()});
    return socket;
  }
  void send_get(tcp::socket& socket, const std::string& target) {
    http::request<http::empty_body> req{http::verb::get, target, 11};
    req.set(http::field::host, "127.0.0.1:" + std::to_string(server_->port()));
    http::write(socket, req);
  }
  std::string path(const std::string& rest) {
    return "/api/sessions/" + std::to_string(id_) + rest;
  }

  store::test::TempFolder folder_;
  std::filesystem::path db_;
  std::int64_t id_ = 0;
  std::unique_ptr<rt::Station> station_;
  std::unique_ptr<server::StationServer> server_;
  std::unique_ptr<server::SessionApi> api_;
  net::io_context ioc_;
};

class WideSendBuffer : public StreamedResponsesTest,
                       public ::testing::WithParamInterface<const char*> {};

TEST_P(WideSendBuffer, WhileAHeavyResponseStreamsThenTheConnectionsOwnAgain) {
  tcp::socket client = connect();
  int fd = -1;
  for (int i = 0; i < 5000 && fd < 0; ++i) {  // until the server has accepted it
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    fd = server_end(client);
  }
  ASSERT_GE(fd, 0) << "the server's end of the connection was not found";
  const int own = send_buffer(fd);
  EXPECT_LT(own, static_cast<int>(kStreamBuffer)) << "the connection's own buffer is small";

  send_get(client, path(GetParam()));
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 << 20);
  http::read_header(client, buffer, parser);
  ASSERT_EQ(parser.get().result_int(), 200);
  EXPECT_EQ(parser.get()[http::field::transfer_encoding], "chunked");
  // The headers went out: the body streams through the wide buffer (the client reads nothing
  // more yet, so the server is still writing it).
  EXPECT_GE(send_buffer(fd), static_cast<int>(kStreamBuffer));
  http::read(client, buffer, parser);
  EXPECT_GT(parser.get().body().size(), 1u << 20) << "a body larger than every buffer";

  // The next request on the same connection: by its answer the connection has its own again.
  send_get(client, path(""));
  http::response<http::string_body> next;
  http::read(client, buffer, next);
  EXPECT_EQ(next.result_int(), 200);
  EXPECT_EQ(send_buffer(fd), own);
}

INSTANTIATE_TEST_SUITE_P(HeavyResponses, WideSendBuffer,
                         ::testing::Values("/export.csv", "/export.mcap",
                                           "/samples?max_points=100000"));

// One heavy read at a time: an export that a client does not read holds the only slot.
class OneHeavyRead : public StreamedResponsesTest {
  void customize(server::SessionApiOptions& o) override { o.max_heavy_requests = 1; }
};

TEST_F(OneHeavyRead, AnMcapExportIsAHeavyReadOfTheBudget) {
  tcp::socket silent = connect();
  send_get(silent, path("/export.mcap"));
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  http::read_header(silent, buffer, parser);  // streaming, never read further
  ASSERT_EQ(parser.get().result_int(), 200);

  HttpResult busy = http_request(server_->port(), http::verb::get, path("/export.csv"));
  EXPECT_EQ(busy.status, 503) << busy.body.substr(0, 200);
  EXPECT_NE(busy.body.find("too many large responses"), std::string::npos) << busy.body;
  busy = http_request(server_->port(), http::verb::get, path("/export.mcap"));
  EXPECT_EQ(busy.status, 503) << busy.body.substr(0, 200);
  EXPECT_EQ(http_request(server_->port(), http::verb::get, path("")).status, 200)
      << "a light request is served meanwhile";

  silent.close();  // the export ends with its connection and gives its slot back
  HttpResult served;
  for (int i = 0; i < 3000 && served.status != 200; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    served = http_request(server_->port(), http::verb::get, path("/export.csv?to=0.01"));
  }
  EXPECT_EQ(served.status, 200) << served.body.substr(0, 200);
}

}  // namespace
}  // namespace krhr::test
