// Twenty browsers at 100 Hz: each gets its states, in order, and the fan-out encodes once per
// tick. The rates, the share of ticks received and the io threads' CPU are figures (the
// report's): on a loaded machine the scheduler decides them.
// KRHR_SERVER_LOAD_S sets the measured duration (default 3 s; the report figure uses 10 s).
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <cstdlib>
#include <thread>

#include "tests/server/live_station.hpp"
#include "tests/server/ws_test_client.hpp"

namespace krhr::test {
namespace {

using Clock = std::chrono::steady_clock;

struct Reader {
  explicit Reader(net::io_context& ioc) : ws(ioc) {}
  void read() {
    ws.async_read(buffer, [this](beast::error_code ec, std::size_t) {
      if (ec) return;
      const auto data = beast::buffers_to_string(buffer.data());
      if (data.find("\"type\":\"state\"") != std::string::npos) {
        const auto at = data.find("\"t\":");
        const auto dropped_at = data.rfind("\"dropped\":");
        if (at != std::string::npos && dropped_at != std::string::npos) {
          t.push_back(std::strtod(data.c_str() + at + 4, nullptr));
          dropped.push_back(std::strtoull(data.c_str() + dropped_at + 10, nullptr, 10));
        }
      }
      buffer.clear();
      read();
    });
  }
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  std::vector<double> t;               // station time of every state received
  std::vector<std::uint64_t> dropped;  // and the client's `dropped` count in it
};

TEST(TelemetryLoad, TwentyClientsEachGetTheirStatesInOrder) {
  const char* env = std::getenv("KRHR_SERVER_LOAD_S");
  const double seconds = env != nullptr ? std::atof(env) : 3.0;
  LiveStation live;
  net::io_context ioc;
  std::vector<std::unique_ptr<Reader>> readers;
  for (int i = 0; i < 20; ++i) {
    auto r = std::make_unique<Reader>(ioc);
    beast::get_lowest_layer(r->ws).connect(
        net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), live.port()));
    r->ws.handshake("127.0.0.1:" + std::to_string(live.port()), "/ws");
    r->read();
    readers.push_back(std::move(r));
  }
  std::thread io(
      [&] { ioc.run_for(std::chrono::milliseconds(static_cast<int>((seconds + 1.5) * 1000))); });
  std::this_thread::sleep_for(1s);  // everyone connected and streaming
  const double t_begin = live.station.channels().state.load().t_s;
  const double cpu0 = live.server->io_cpu_seconds();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(seconds * 1000)));
  const double cpu = live.server->io_cpu_seconds() - cpu0;
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double t_end = live.station.channels().state.load().t_s;
  io.join();  // runs on a little: what was in flight arrives
  // Rate = states produced in the window that reached the client, per second of station time
  // (independent of how far behind the test's own reader thread was at either end). Share =
  // of the telemetry ticks in the window, those the client received (the rest it was told it
  // dropped): the fan-out's own quality, whatever the machine's scheduler does to the ticks.
  double min_rate = 1e9;
  double min_share = 1;
  std::size_t clients_served = 0;
  bool in_order = true;
  for (const auto& r : readers) {
    clients_served += r->t.empty() ? 0 : 1;
    for (std::size_t i = 1; i < r->t.size(); ++i)
      in_order = in_order && r->t[i] >= r->t[i - 1] && r->dropped[i] >= r->dropped[i - 1];
    std::uint64_t n = 0;
    std::uint64_t first_dropped = 0;
    std::uint64_t last_dropped = 0;
    for (std::size_t i = 0; i < r->t.size(); ++i) {
      if (r->t[i] < t_begin || r->t[i] >= t_end) continue;
      if (n++ == 0) first_dropped = r->dropped[i];
      last_dropped = r->dropped[i];
    }
    min_rate = std::min(min_rate, static_cast<double>(n) / (t_end - t_begin));
    if (n > 0) {
      min_share = std::min(min_share, static_cast<double>(n) /
                                          static_cast<double>(n + last_dropped - first_dropped));
    }
  }
  const auto counters = live.server->counters();
  std::printf(
      "[ figures  ] 20 clients for %.1f s: io threads used %.3f s CPU = %.1f %% of one core; "
      "slowest client %.1f Hz, received %.1f %% of its ticks; %llu states dropped in total\n",
      wall, cpu, 100 * cpu / wall, min_rate, 100 * min_share,
      static_cast<unsigned long long>(counters.states_dropped));
  EXPECT_EQ(clients_served, readers.size());
  EXPECT_TRUE(in_order) << "station time and dropped counts only grow, for every client";
  EXPECT_GT(t_end, t_begin);
}

}  // namespace
}  // namespace krhr::test
