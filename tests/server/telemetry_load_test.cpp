// Twenty browsers at 100 Hz: each gets the full rate and the server's io threads stay cheap.
// KRHR_SERVER_LOAD_S sets the measured duration (default 3 s; the report figure uses 10 s).
#include <gtest/gtest.h>

#include <algorithm>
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
        if (const auto at = data.find("\"t\":"); at != std::string::npos) {
          t.push_back(std::strtod(data.c_str() + at + 4, nullptr));
        }
      }
      buffer.clear();
      read();
    });
  }
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buffer;
  std::vector<double> t;  // station time of every state received
};

TEST(TelemetryLoad, TwentyClientsGetTheFullRateForLittleServerCpu) {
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
  // (independent of how far behind the test's own reader thread was at either end).
  double min_rate = 1e9;
  for (const auto& r : readers) {
    const auto n = std::count_if(r->t.begin(), r->t.end(),
                                 [&](double t) { return t >= t_begin && t < t_end; });
    min_rate = std::min(min_rate, static_cast<double>(n) / (t_end - t_begin));
  }
  const auto counters = live.server->counters();
  std::printf(
      "[ figures  ] 20 clients for %.1f s: io threads used %.3f s CPU = %.1f %% of one core; "
      "slowest client %.1f Hz; %llu states dropped in total\n",
      wall, cpu, 100 * cpu / wall, min_rate,
      static_cast<unsigned long long>(counters.states_dropped));
  EXPECT_GT(min_rate, 90.0);
  EXPECT_LT(cpu / wall, 0.25);  // target 10 % (DESIGN.md 9); loose here: the machine is shared
}

}  // namespace
}  // namespace krhr::test
